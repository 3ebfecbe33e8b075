# SPDX-License-Identifier: BSD-3-Clause
# Versioned, CRC-checked records in the EEPROM (field calibration, later the parameter store).
# The CRC is the logger's table-driven CRC-16/CCITT (one implementation in the image).
quad_library(storage SOURCES storage.cpp DEPENDS hal_headers logger)
