# The examples against an installed tribodyn, through its CMake package:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-examples && build-examples/enhanced_table1
# (not part of tribodyn's own build; scripts/check-install runs them)
cmake_minimum_required(VERSION 3.25)
project(tribodyn_examples LANGUAGES C)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

find_package(tribodyn REQUIRED)
foreach(example enhanced_table1 ehl_contact)
  add_executable(${example} ${example}.c)
  target_compile_options(${example} PRIVATE -Wall -Wextra -Werror)
  target_link_libraries(${example} PRIVATE tribodyn::tribodyn)
endforeach()
