// SPDX-License-Identifier: BSD-3-Clause
// main.cpp - the firmware's entry point: bring-up, then the main loop for ever (app.cpp).
#include "app.h"

int main() {
  app::setup();
  for (;;) app::run_iteration();
}
