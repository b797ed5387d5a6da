# One physical step each, plus plan.cpp (scene -> which systems run).
add_library(avalanche_systems STATIC
  neighbor_rebuild.cpp contact_update.cpp contact_force.cpp contact_pipeline.cpp normal_force.cpp tangential_force.cpp
  force_accumulate.cpp integrate.cpp affine_shear.cpp stress.cpp avalanche_tracker.cpp
  health_check.cpp packing.cpp plan.cpp event_capture.cpp)
target_link_libraries(avalanche_systems PUBLIC avalanche_engine avalanche_kernels avalanche_spectrum
                                        PRIVATE avalanche_warnings)
