# the simulation and its measurements: plain C++, no GL, no UI
add_library(hopper_engine STATIC
  params.cpp
  param_table.cpp
  hopper_walls.cpp
  fill.cpp
  neighbor_list.cpp
  thread_pool.cpp
  simulation.cpp
  colormap.cpp
  density_boxes.cpp
  spectrum.cpp
  discharge.cpp
  jam.cpp
  stagnant.cpp
  contrast.cpp
  measurements.cpp
  simulation_kick.cpp
  runner.cpp
  command_script.cpp
  checkpoint.cpp
  memory_estimate.cpp
  contact_batch.cpp
  pair_scan.cpp
  integrate.cpp
  team_split.cpp
)
target_include_directories(hopper_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hopper_engine PUBLIC Threads::Threads Eigen3::Eigen PkgConfig::FFTW3)
# the batch kernel vectorises: square roots without errno, and no floating
# point traps, so that the compiler may compute both sides of a select (the
# values are the same IEEE results)
set_source_files_properties(contact_batch.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math")
