# The desktop window as a user runs it. gui_tests start `hopper` under a
# virtual X display (Xvfb, Debian's xvfb) with a script of timed
# commands and check what it leaves behind (a screenshot, a movie, a report,
# the settings); window_cli_tests need no display (what `hopper` says
# without one, and bad input refused before any window opens), nor do
# gui_parts_tests (the window's parts that draw nothing).
pkg_check_modules(HOPPER_GUI_TEST_STB REQUIRED IMPORTED_TARGET stb)

add_executable(window_cli_tests test_window_cli.cpp)
target_link_libraries(window_cli_tests PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(window_cli_tests PRIVATE HOPPER_EXE="$<TARGET_FILE:hopper>")
add_dependencies(window_cli_tests hopper)
gtest_discover_tests(window_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "app")

add_executable(gui_parts_tests test_gui_parts.cpp)
target_link_libraries(gui_parts_tests PRIVATE hopper_gui GTest::gtest GTest::gtest_main)
gtest_discover_tests(gui_parts_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "app")

find_program(HOPPER_XVFB Xvfb)
if(HOPPER_XVFB)
  add_executable(gui_tests test_gui.cpp)
  target_link_libraries(gui_tests PRIVATE GTest::gtest GTest::gtest_main PkgConfig::HOPPER_GUI_TEST_STB)
  target_compile_definitions(gui_tests PRIVATE HOPPER_EXE="$<TARGET_FILE:hopper>"
                             HOPPER_XVFB="${HOPPER_XVFB}")
  add_dependencies(gui_tests hopper)
  gtest_discover_tests(gui_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "gui" TIMEOUT 300)
else()
  message(STATUS "Xvfb not found (Debian package xvfb): the window tests are not built")
endif()
