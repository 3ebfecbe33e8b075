# SPDX-License-Identifier: BSD-3-Clause
quad_library(quad_types)
