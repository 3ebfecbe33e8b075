# SPDX-License-Identifier: BSD-3-Clause
# Helpers shared by every CMakeLists.txt in the tree.

# Warnings for code that runs on the target (hal, libs, firmware), on both builds. On the host
# build target code also gets -Wdouble-promotion: there a stray double makes the host tests
# compute something other than the AVR (where double is float, and avr-libc's sinf/expf even
# return double, so the warning means nothing there). Host tests and tools do not get it
# (gtest's EXPECT_NEAR promotes on purpose).
set(QUAD_WARNINGS -Wall -Wextra -Werror -Wshadow -Wundef -Wpointer-arith -Wcast-align)
if(QUAD_TARGET_AVR)
  set(QUAD_TARGET_WARNINGS ${QUAD_WARNINGS})
else()
  set(QUAD_TARGET_WARNINGS ${QUAD_WARNINGS} -Wdouble-promotion)
endif()

# Adds every immediate sub-folder of DIR that has a CMakeLists.txt, sorted.
function(quad_add_subdirectories dir)
  file(GLOB _children LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*")
  list(SORT _children)
  foreach(_child IN LISTS _children)
    if(IS_DIRECTORY "${_child}" AND EXISTS "${_child}/CMakeLists.txt")
      add_subdirectory("${_child}")
    endif()
  endforeach()
endfunction()

# quad_library(<name> [SOURCES ...] [DEPENDS ...])
# A library of target code: compiled for the AVR and for the host, public header(s) in its own
# folder, touching hardware only through quad::hal. Without SOURCES it is header-only.
function(quad_library name)
  cmake_parse_arguments(Q "" "" "SOURCES;DEPENDS" ${ARGN})
  if(Q_SOURCES)
    add_library(${name} STATIC ${Q_SOURCES})
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_options(${name} PRIVATE ${QUAD_TARGET_WARNINGS})
    target_link_libraries(${name} PUBLIC ${Q_DEPENDS})
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${Q_DEPENDS})
  endif()
  add_library(quad::${name} ALIAS ${name})
endfunction()

# quad_gtest(<name> SOURCES ... [LIBS ...])
# A host GoogleTest executable; each test case becomes one ctest entry. Links only what it names
# (the module under test and its fakes), Betaflight style.
function(quad_gtest name)
  if(QUAD_TARGET_AVR)
    return()
  endif()
  cmake_parse_arguments(Q "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${Q_SOURCES})
  target_compile_options(${name} PRIVATE ${QUAD_WARNINGS})
  target_link_libraries(${name} PRIVATE ${Q_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 30)
endfunction()

# quad_version(<out>): project version plus the git commit, for the start-up banner.
function(quad_version out)
  set(_v "${PROJECT_VERSION}")
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} describe --always --dirty --abbrev=8
                    OUTPUT_VARIABLE _g OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
    if(_rc EQUAL 0 AND _g)
      set(_v "${_v}+${_g}")
    endif()
  endif()
  set(${out} "${_v}" PARENT_SCOPE)
endfunction()

# quad_host_library(<name> SOURCES ... [LIBS ...])
# A host-only library for tools (C++17, may use Eigen, nlohmann_json, CLI11 and the standard
# library freely). Its headers are found from its own folder.
function(quad_host_library name)
  if(QUAD_TARGET_AVR)
    return()
  endif()
  cmake_parse_arguments(Q "" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} STATIC ${Q_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_features(${name} PUBLIC cxx_std_17)
  target_compile_options(${name} PRIVATE ${QUAD_WARNINGS})
  target_link_libraries(${name} PUBLIC ${Q_LIBS})
endfunction()

# quad_tool(<quad-name> SOURCES ... [LIBS ...])
# A host command-line tool, named quad-<job>; the binary lands in build/<preset>/bin.
function(quad_tool name)
  if(QUAD_TARGET_AVR)
    return()
  endif()
  cmake_parse_arguments(Q "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${Q_SOURCES})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_compile_options(${name} PRIVATE ${QUAD_WARNINGS})
  target_link_libraries(${name} PRIVATE ${Q_LIBS})
  # `quad-<job> --version` prints "<name> <version>", the version the firmware banner prints.
  target_compile_definitions(${name} PRIVATE QUAD_TOOL_VERSION="${name} ${QUAD_VERSION_STRING}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  # Every tool is tested for it here, so a new quad-* tool cannot ship without it.
  add_test(NAME tools.version.${name} COMMAND ${name} --version)
  set_tests_properties(tools.version.${name} PROPERTIES
    PASS_REGULAR_EXPRESSION "^${name} ${PROJECT_VERSION}(\\+[0-9a-f]+(-dirty)?)?\n$")
endfunction()

# quad_fuzz(<name> SOURCES ... [INCLUDES ...] [DEFINES ...] [SECONDS n] [CORPUS dir] [STD std])
# A libFuzzer target, built with clang++ -fsanitize=fuzzer,address,undefined directly from the
# listed sources (the host build itself uses g++), and a ctest entry that runs it for a bounded
# time (default 20 s) from an optional seed corpus. A crash, leak, UB report or hang fails it.
find_program(QUAD_CLANGXX NAMES clang++ clang++-14)
function(quad_fuzz name)
  if(QUAD_TARGET_AVR)
    return()
  endif()
  cmake_parse_arguments(Q "" "SECONDS;CORPUS;STD" "SOURCES;INCLUDES;DEFINES" ${ARGN})
  if(NOT Q_STD)
    set(Q_STD gnu++14)  # target code; host-library fuzz targets pass c++17
  endif()
  if(NOT QUAD_CLANGXX)
    message(FATAL_ERROR "quad_fuzz(${name}): clang++ not found (tools/install-deps installs it)")
  endif()
  if(NOT Q_SECONDS)
    set(Q_SECONDS 20)
  endif()
  set(_srcs)
  foreach(_s IN LISTS Q_SOURCES)
    get_filename_component(_abs ${_s} ABSOLUTE)
    list(APPEND _srcs ${_abs})
  endforeach()
  set(_incs)
  foreach(_i IN LISTS Q_INCLUDES)
    get_filename_component(_abs ${_i} ABSOLUTE)
    list(APPEND _incs -I${_abs})
  endforeach()
  # The board's definitions (F_CPU, memory sizes: cmake/QuadBoard.cmake) reach clang++ too, as
  # they reach every target of the build through add_compile_definitions().
  get_directory_property(_board_defs COMPILE_DEFINITIONS)
  set(_defs)
  foreach(_d IN LISTS _board_defs Q_DEFINES)
    list(APPEND _defs -D${_d})
  endforeach()
  set(_bin ${CMAKE_CURRENT_BINARY_DIR}/${name})
  add_custom_command(OUTPUT ${_bin}
    COMMAND ${QUAD_CLANGXX} -std=${Q_STD} -g -O1 -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=all ${_defs} ${_incs} ${_srcs} -o ${_bin}
    DEPENDS ${_srcs}
    COMMENT "libFuzzer: ${name}"
    VERBATIM)
  add_custom_target(${name}_build ALL DEPENDS ${_bin})
  # One string for sh -c: a CMake list would reach the shell joined by ';', a command separator.
  set(_run_args "-max_total_time=${Q_SECONDS} -timeout=5 -rss_limit_mb=2048 -print_final_stats=1")
  set(_corpus_dir ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  set(_dirs "'${_corpus_dir}'")
  if(Q_CORPUS)
    get_filename_component(_seed ${Q_CORPUS} ABSOLUTE)
    set(_dirs "${_dirs} '${_seed}'")
  endif()
  add_test(NAME fuzz.${name}
    COMMAND sh -c "mkdir -p '${_corpus_dir}' && exec '${_bin}' ${_run_args} ${_dirs}")
  math(EXPR _timeout "${Q_SECONDS} * 3 + 60")
  set_tests_properties(fuzz.${name} PROPERTIES TIMEOUT ${_timeout})
endfunction()
