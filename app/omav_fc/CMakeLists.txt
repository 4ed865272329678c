# omav_fc: the onboard flight-controller binary (issue 5). omav_heap_hook replaces operator
# new and the C allocator, rt_hooks.cpp interposes pthread_mutex_lock/rwlock acquisitions for
# the real-time monitors; under ThreadSanitizer the lock interposer would hide locks from TSan,
# so it is left out there.
find_package(CLI11 REQUIRED)
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(OMAV_SANITIZE MATCHES "thread")
  list(FILTER _srcs EXCLUDE REGEX "rt_hooks\\.cpp$")
endif()
# ROS 2 over DDS (issue 13): dds_node/dds_mocap need drivers/dds (absent with -DOMAV_DDS=OFF;
# dds_compose.cpp then refuses `dds.enabled` and --state dds at start-up).
if(NOT TARGET omav_dds)
  list(FILTER _srcs EXCLUDE REGEX "dds_(node|mocap)\\.cpp$")
endif()
add_executable(omav_fc ${_srcs})
if(TARGET omav_dds)
  target_link_libraries(omav_fc PRIVATE omav_dds)
  target_compile_definitions(omav_fc PRIVATE OMAV_HAVE_DDS=1)
endif()
target_link_libraries(omav_fc PRIVATE omav_runtime omav_flight omav_faults omav_telemetry omav_config
                                      omav_sim_hal omav_drivers CLI11::CLI11 Threads::Threads)
target_link_libraries(omav_fc PRIVATE omav_heap_hook omav_build_isa omav_compose omav_trajectory omav_ops)
target_compile_definitions(omav_fc PRIVATE OMAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
omav_strict_warnings(omav_fc)
