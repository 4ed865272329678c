# omav_runtime: real-time primitives of the onboard binary (periodic loops, lock-free
# exchange, RT setup, health histograms, failsafe machine, allocation/lock monitors).
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _srcs EXCLUDE REGEX "/(heap_hook|build_isa|build_isa_flags)\\.cpp$")
add_library(omav_runtime STATIC ${_srcs})
target_include_directories(omav_runtime PUBLIC ${PROJECT_SOURCE_DIR})
# hal/ and core/ headers (plain data: the actuator command).
target_link_libraries(omav_runtime PUBLIC omav_hal Eigen3::Eigen Threads::Threads)
omav_strict_warnings(omav_runtime)
target_link_libraries(omav_app_libs INTERFACE omav_runtime)

# omav_heap_hook: the process's replacement operator new/delete and C allocator entry points
# (heap_hook.hpp). An OBJECT library, never part of an archive: a replacement operator new must
# be linked on purpose, by omav_fc and by every test executable (tests/CMakeLists.txt), not
# pulled into whatever links omav_runtime.
add_library(omav_heap_hook OBJECT heap_hook.cpp)
target_include_directories(omav_heap_hook PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(omav_heap_hook PUBLIC omav_runtime)
target_compile_options(omav_heap_hook PRIVATE -fno-builtin)
omav_strict_warnings(omav_heap_hook)

# omav_build_isa: the load-time check that this CPU has the ISA extensions the build was compiled
# for (build_isa.hpp; OMAV_MARCH / OMAV_NATIVE, issue 14). An OBJECT library for the same reason
# as the heap hook: its constructor must be linked on purpose (omav_fc, omav_sim), not only when
# some symbol of an archive member happens to be referenced. build_isa.cpp itself is compiled
# for the baseline ISA (the last -march wins), build_isa_flags.cpp with the build's flags.
add_library(omav_build_isa OBJECT build_isa.cpp build_isa_flags.cpp)
target_include_directories(omav_build_isa PUBLIC ${PROJECT_SOURCE_DIR})
# Always on x86-64, not only with OMAV_MARCH / OMAV_NATIVE: a -march in CMAKE_CXX_FLAGS tunes the
# build as well, and the check must not itself use what it checks for.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(build_isa.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64;-mtune=generic")
endif()
omav_strict_warnings(omav_build_isa)
