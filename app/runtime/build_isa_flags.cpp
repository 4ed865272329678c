// Compiled with the build's own flags (OMAV_MARCH / OMAV_NATIVE): what the compiler was allowed
// to use, as constant data only (no code here runs before the check in build_isa.cpp).
namespace omav::runtime::detail {

extern const char* const kBuildIsaRequired;
const char* const kBuildIsaRequired = ""
#if defined(__x86_64__)
#if defined(__SSE3__)
                                      " sse3"
#endif
#if defined(__SSSE3__)
                                      " ssse3"
#endif
#if defined(__SSE4_1__)
                                      " sse4.1"
#endif
#if defined(__SSE4_2__)
                                      " sse4.2"
#endif
#if defined(__POPCNT__)
                                      " popcnt"
#endif
#if defined(__AVX__)
                                      " avx"
#endif
#if defined(__AVX2__)
                                      " avx2"
#endif
#if defined(__FMA__)
                                      " fma"
#endif
#if defined(__BMI__)
                                      " bmi"
#endif
#if defined(__BMI2__)
                                      " bmi2"
#endif
#if defined(__AVX512F__)
                                      " avx512f"
#endif
#if defined(__AVX512VL__)
                                      " avx512vl"
#endif
#if defined(__AVX512BW__)
                                      " avx512bw"
#endif
#if defined(__AVX512DQ__)
                                      " avx512dq"
#endif
#if defined(__AVX512CD__)
                                      " avx512cd"
#endif
#endif
    ;

}  // namespace omav::runtime::detail
