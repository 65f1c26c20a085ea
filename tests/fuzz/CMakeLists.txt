# libFuzzer targets (-DTD_FUZZ=ON, the `fuzz` preset): clang only. Each one
# compiles the core sources it reaches itself, so that only they carry the
# fuzzer's coverage instrumentation and the rest of the project is not built.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TD_FUZZ needs clang (-fsanitize=fuzzer): configure with the fuzz preset")
endif()

set(TD_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

add_executable(fuzz_preset fuzz_preset.c
  ${PROJECT_SOURCE_DIR}/core/td_preset.c
  ${PROJECT_SOURCE_DIR}/core/td_params.c
  ${PROJECT_SOURCE_DIR}/core/td_gear.c
  ${PROJECT_SOURCE_DIR}/core/td_atomic.c
  ${PROJECT_SOURCE_DIR}/core/td_status.c)
target_include_directories(fuzz_preset PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_compile_options(fuzz_preset PRIVATE ${TD_FUZZ_FLAGS})
target_link_options(fuzz_preset PRIVATE ${TD_FUZZ_FLAGS})
target_link_libraries(fuzz_preset PRIVATE PkgConfig::INIH ${MATH_LIBRARY})
