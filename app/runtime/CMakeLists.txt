# omav_runtime: real-time primitives of the onboard binary (periodic loops, lock-free
# exchange, RT setup, health histograms, failsafe machine, allocation/lock monitors).
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(omav_runtime STATIC ${_srcs})
target_include_directories(omav_runtime PUBLIC ${PROJECT_SOURCE_DIR})
# Header-only use of hal/ and core/ (plain data); no link dependency on their libraries.
target_link_libraries(omav_runtime PUBLIC Eigen3::Eigen Threads::Threads)
omav_strict_warnings(omav_runtime)
target_link_libraries(omav_app_libs INTERFACE omav_runtime)
