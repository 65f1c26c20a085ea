cmake_minimum_required(VERSION 3.25)
project(tribodyn VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# POSIX and M_PI under -std=c11
add_compile_definitions(_DEFAULT_SOURCE TD_VERSION="${PROJECT_VERSION}"
                        TD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

option(TD_WERROR "Treat warnings as errors" ON)
add_compile_options(-Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
if(TD_WERROR)
  add_compile_options(-Werror)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke)
# cblas_dgemv for the EHL deformation of a stretched inlet (the BLAS that
# LAPACK already loads)
pkg_check_modules(BLAS REQUIRED IMPORTED_TARGET blas)
find_package(Threads REQUIRED)
find_library(SUNDIALS_ARKODE sundials_arkode REQUIRED)
find_library(SUNDIALS_NVECSERIAL sundials_nvecserial REQUIRED)
find_library(MATH_LIBRARY m REQUIRED)

add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(bench)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)

# libFuzzer targets (clang; the `fuzz` preset): off in the normal builds
option(TD_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(TD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
