cmake_minimum_required(VERSION 3.25)
# The version, the one place: --version (TD_VERSION), the CSV and figure
# headers, tribodyn.pc, the CMake package, the shared library's file name and
# SONAME, and the .deb (CHANGELOG.md says what each version brought).
project(tribodyn VERSION 0.2.0 LANGUAGES C
        DESCRIPTION "Spur gear tribo-dynamics: EHL line contacts, oil film stiffness and damping, gear dynamics")
# The ABI number in libtribodyn's SONAME (libtribodyn.so.TD_SOVERSION): the
# major version from 1.0 on; before it, the public structs may change with
# any minor release, so the SONAME carries the minor too (0.2: libtribodyn.so.0.2).
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(TD_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(TD_SOVERSION ${PROJECT_VERSION_MAJOR})
endif()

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

include(GNUInstallDirs)

add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(bench)
add_subdirectory(app)

# install rules of everything but the programs (app/) and the library (core/),
# the pkg-config file, the CMake package and the .deb
include(cmake/TribodynInstall.cmake)

enable_testing()
add_subdirectory(tests)

# libFuzzer targets (clang; the `fuzz` preset): off in the normal builds
option(TD_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(TD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
