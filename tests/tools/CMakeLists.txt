# SPDX-License-Identifier: BSD-3-Clause
quad_add_subdirectories(.)
