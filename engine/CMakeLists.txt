# Ground floor: stores, box, scene, scheduler, the one HDF5 layer (h5), the run file, its reader
# and the checkpoint. Names no system.
add_library(avalanche_engine STATIC parallel.cpp stores.cpp scene.cpp contact_model.cpp schedule.cpp h5.cpp run_file.cpp
                                    run_reader.cpp checkpoint.cpp)
target_include_directories(avalanche_engine PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated
                                                  ${HDF5_INCLUDE_DIRS})
target_link_libraries(avalanche_engine PUBLIC xsimd TBB::tbb Threads::Threads tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES}
                                       PRIVATE Boost::headers avalanche_warnings)
