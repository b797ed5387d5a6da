# Ground floor: stores, box, scene, scheduler, run-file I/O. Names no system.
add_library(avalanche_engine STATIC stores.cpp scene.cpp schedule.cpp h5.cpp run_file.cpp
                                    checkpoint.cpp)
target_include_directories(avalanche_engine PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated
                                                  ${HDF5_INCLUDE_DIRS})
target_link_libraries(avalanche_engine PUBLIC xsimd TBB::tbb tomlplusplus::tomlplusplus ${HDF5_C_LIBRARIES}
                                       PRIVATE avalanche_warnings)
