# SPDX-License-Identifier: BSD-3-Clause
# Field calibration: accelerometer level and six-position, compass ellipsoid, transmitter
# endpoints, ESC throttle range; the EEPROM record's layout and the sample corrector.
quad_library(calibration SOURCES calibration.cpp fits.cpp session.cpp DEPENDS quad_types receiver stick_mapping storage hal_headers)
