# The LAMMPS bridge against the real LAMMPS program (Debian's lammps and its
# MPI): single collisions in both codes, and round trips (export a small
# preset, run lmp on one and on two ranks, import the dumps, compare the
# discharge with hopper's own run). Without lmp the tests report themselves
# skipped.
find_program(HOPPER_LMP lmp)
find_program(HOPPER_MPIRUN mpirun)
add_executable(lammps_tests test_lammps_roundtrip.cpp test_lammps_contact.cpp)
target_link_libraries(lammps_tests PRIVATE hopper_app_core GTest::gtest GTest::gtest_main)
target_compile_definitions(lammps_tests PRIVATE
  HOPPER_EXE="$<TARGET_FILE:hopper>"
  HOPPER_LMP="${HOPPER_LMP}"
  HOPPER_MPIRUN="${HOPPER_MPIRUN}")
add_dependencies(lammps_tests hopper)
# (HWLOC_COMPONENTS=-gl: MPI's hwloc would otherwise look for GPUs on every
# X display it can open, whatever DISPLAY says, among them the window tests'
# Xvfb; when that one stops under it, Xlib ends lmp, and MPI_Init fails)
gtest_discover_tests(lammps_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "lammps" TIMEOUT 900 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
  ENVIRONMENT "HWLOC_COMPONENTS=-gl")
