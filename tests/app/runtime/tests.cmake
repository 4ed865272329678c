# The load-time ISA check (app/runtime/build_isa.hpp).
if(TARGET app_runtime_build_isa_test)
  target_link_libraries(app_runtime_build_isa_test PRIVATE omav_build_isa)
endif()
# End to end on x86-64 hosts: a probe made of the check (compiled for the baseline) and its
# flags file compiled for x86-64-v3 (AVX2, FMA, ...), whatever the build's own level; the
# source properties below hold for this directory's targets only. tests/app/runtime/
# build_isa_probe.sh runs it under qemu-x86_64 (Debian qemu-user, installed by tools/omav test)
# as a CPU without AVX2 and as one with it.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT CMAKE_CROSSCOMPILING AND NOT OMAV_SANITIZE)
  set(_isa ${PROJECT_SOURCE_DIR}/app/runtime)
  add_executable(omav_build_isa_probe ${CMAKE_CURRENT_LIST_DIR}/build_isa_probe.cpp ${_isa}/build_isa.cpp
                                      ${_isa}/build_isa_flags.cpp)
  target_include_directories(omav_build_isa_probe PRIVATE ${PROJECT_SOURCE_DIR})
  set_source_files_properties(${_isa}/build_isa.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64;-mtune=generic")
  set_source_files_properties(${_isa}/build_isa_flags.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v3")
  omav_strict_warnings(omav_build_isa_probe)
  add_test(NAME app_runtime_build_isa_refuses_a_cpu_without_the_build_isa
           COMMAND ${CMAKE_CURRENT_LIST_DIR}/build_isa_probe.sh $<TARGET_FILE:omav_build_isa_probe>)
  set_tests_properties(app_runtime_build_isa_refuses_a_cpu_without_the_build_isa PROPERTIES LABELS "unit" TIMEOUT 60)
endif()
