include(GoogleTest)

add_library(nigori_test_main STATIC support/test_main.cpp)
target_link_libraries(nigori_test_main PUBLIC GTest::gtest nigori_options)

# One gtest binary per module; the folder decides the ctest label.
function(nigori_test_binary name label)
  file(GLOB srcs CONFIGURE_DEPENDS ${ARGN})
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE nigori_test_main ${NIGORI_TEST_LIBS} nigori_warnings nigori_options)
  target_compile_definitions(${name} PRIVATE NIGORI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             NIGORI_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ${NIGORI_TEST_PROPERTIES}
                                  DISCOVERY_TIMEOUT 60)
endfunction()

set(NIGORI_TEST_LIBS nigori_core)
nigori_test_binary(nigori_core_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/core/*.cpp)
set(NIGORI_TEST_LIBS nigori_case)
nigori_test_binary(nigori_case_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/case/*.cpp)
set(NIGORI_TEST_LIBS nigori_run nigori_io nigori_case)
nigori_test_binary(nigori_io_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/io/*.cpp)
set(NIGORI_TEST_LIBS nigori_run nigori_case)
nigori_test_binary(nigori_run_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/run/*.cpp)
set(NIGORI_TEST_LIBS nigori_replay nigori_run nigori_io nigori_case)
# Its 1-vs-2-thread runs: OpenMP threads that spin at barriers make them 30x slower on a busy
# machine; sleeping ones change no result.
set(NIGORI_TEST_PROPERTIES ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
nigori_test_binary(nigori_replay_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/replay/*.cpp)
unset(NIGORI_TEST_PROPERTIES)
if(TARGET nigori_replay_tests)
  add_dependencies(nigori_replay_tests nigori)  # the CLI tests run bin/nigori
endif()
set(NIGORI_TEST_LIBS nigori_core nigori_case nigori_run nigori_io)
nigori_test_binary(nigori_verification_tests verification ${CMAKE_CURRENT_SOURCE_DIR}/verification/*.cpp)
nigori_test_binary(nigori_slow_tests slow ${CMAKE_CURRENT_SOURCE_DIR}/slow/*.cpp)
if(TARGET nigori_slow_tests)
  add_dependencies(nigori_slow_tests nigori)  # the McLeod study runs bin/nigori
endif()
set(NIGORI_TEST_LIBS nigori_render)
nigori_test_binary(nigori_render_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/render/*.cpp)
set(NIGORI_TEST_LIBS nigori_shell nigori_replay nigori_run nigori_io nigori_render)
set(NIGORI_TEST_PROPERTIES ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
nigori_test_binary(nigori_shell_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/shell/*.cpp)
unset(NIGORI_TEST_PROPERTIES)
if(TARGET nigori_shell_tests)
  add_dependencies(nigori_shell_tests nigori)  # the tests run bin/nigori
endif()
set(NIGORI_TEST_LIBS nigori_serve nigori_shell nigori_replay nigori_run nigori_io nigori_render)
set(NIGORI_TEST_PROPERTIES ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
nigori_test_binary(nigori_serve_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/unit/serve/*.cpp)
unset(NIGORI_TEST_PROPERTIES)
if(TARGET nigori_serve_tests)
  add_dependencies(nigori_serve_tests nigori)  # the tests run bin/nigori
endif()

# The page of nigori serve in headless Chromium (tests/browser/serve_page.py; Debian chromium
# and python3-websocket, which tools/test installs).
add_test(NAME ServePage.BranchFromThePageEqualsNigoriBranch
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser/serve_page.py
                 --nigori $<TARGET_FILE:nigori> --workdir ${CMAKE_CURRENT_BINARY_DIR}/serve_page)
set_tests_properties(ServePage.BranchFromThePageEqualsNigoriBranch PROPERTIES
                     LABELS unit TIMEOUT 600 ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
