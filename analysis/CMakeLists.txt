# Analysis toolkit (issue 3): reads run files, writes STATS.h5 / JSON, drives figures.py.

# The online spectrum accumulator is an engine system; it links FFTW only so the engine can use
# it without the rest of the analysis.
add_library(avalanche_spectrum STATIC ${PROJECT_SOURCE_DIR}/systems/spectrum_accumulator.cpp)
target_include_directories(avalanche_spectrum PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(avalanche_spectrum PUBLIC PkgConfig::FFTW3 PRIVATE avalanche_warnings)

add_library(avalanche_analysis STATIC
  analyze.cpp
  block_average.cpp
  commands.cpp
  events.cpp
  export_xyz.cpp
  power_law.cpp
  regression.cpp
  scaling.cpp
  spectrum_fit.cpp
  stats_output.cpp)
target_include_directories(avalanche_analysis PUBLIC ${PROJECT_SOURCE_DIR})
# Run files are read, and STATS.h5 written, through the engine's one HDF5 layer.
target_link_libraries(avalanche_analysis
  PUBLIC avalanche_engine nlohmann_json::nlohmann_json CLI11::CLI11 Eigen3::Eigen avalanche_spectrum
  PRIVATE Boost::headers TBB::tbb avalanche_warnings)
# figures.py is found in the source tree unless AVALANCHE_FIGURES_SCRIPT overrides it.
target_compile_definitions(avalanche_analysis
  PRIVATE AVALANCHE_ANALYSIS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
install(FILES figures.py DESTINATION share/avalanche OPTIONAL)
