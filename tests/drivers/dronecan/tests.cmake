# DroneCAN codec fuzzing (issue 6 (d)): a libFuzzer target over the reassembler and decoders,
# built with clang (libFuzzer ships with clang; the project itself may build with gcc) and
# ASan + UBSan, run by ctest for a bounded time (OMAV_FUZZ_SECONDS, default 20 s).
find_program(OMAV_CLANGXX NAMES clang++-14 clang++)
set(OMAV_FUZZ_SECONDS 20 CACHE STRING "Seconds ctest runs the DroneCAN fuzzer")
if(OMAV_CLANGXX)
  file(GLOB _dc_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/drivers/dronecan/*.cpp)
  # The headers too: a change to one must rebuild the fuzzer (it is built outside CMake's
  # dependency scanning).
  file(GLOB _dc_hdrs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/drivers/dronecan/*.hpp)
  set(_fuzz_src ${CMAKE_CURRENT_LIST_DIR}/fuzz_dronecan.cpp)
  set(_fuzz_bin ${PROJECT_BINARY_DIR}/fuzz/fuzz_dronecan)
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_custom_command(
    OUTPUT ${_fuzz_bin}
    COMMAND ${OMAV_CLANGXX} -std=c++17 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${PROJECT_SOURCE_DIR} ${_fuzz_src} ${_dc_srcs} -o ${_fuzz_bin}
    DEPENDS ${_fuzz_src} ${_dc_srcs} ${_dc_hdrs}
    COMMENT "Building libFuzzer target fuzz_dronecan with clang"
    VERBATIM)
  add_custom_target(fuzz_dronecan ALL DEPENDS ${_fuzz_bin})
  set(_corpus ${PROJECT_BINARY_DIR}/fuzz/fuzz_dronecan_corpus)
  add_test(NAME drivers_dronecan_fuzz
           COMMAND ${CMAKE_COMMAND} -E env UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
                   ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
                   sh -c "mkdir -p '${_corpus}' && exec '${_fuzz_bin}' -max_total_time=${OMAV_FUZZ_SECONDS} -max_len=512 -print_final_stats=1 '${_corpus}'")
  set_tests_properties(drivers_dronecan_fuzz PROPERTIES LABELS "fuzz" TIMEOUT 300)
else()
  # No clang: the fuzz test is reported as failing rather than silently skipped.
  add_test(NAME drivers_dronecan_fuzz COMMAND sh -c "echo 'clang++ not found: apt-get install clang-14' >&2; exit 1")
endif()
