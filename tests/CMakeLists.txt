# Unit, validation and end-to-end tests, all under ctest.
add_library(tdtestsupport STATIC support/minijson.c support/spawn.c)
target_include_directories(tdtestsupport PUBLIC support)

function(td_test name)
  add_executable(${name} ${name}.c ${ARGN})
  target_link_libraries(${name} PRIVATE tdcore PkgConfig::CMOCKA tdtestsupport)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "TD_SOURCE_DIR=${PROJECT_SOURCE_DIR};TD_BINARY=$<TARGET_FILE:tribodyn>")
endfunction()


td_test(test_params)
td_test(test_preset)
td_test(test_gear)
td_test(test_mesh)
td_test(test_dynamics)
td_test(test_analysis)
td_test(test_rheology)
td_test(test_ehl)
td_test(test_film)
td_test(test_sweep)
td_test(test_map_pack)
# the tests of code that runs on several threads (the film table's two, the
# sweeps' and basins' OpenMP threads; test_tui: the explorer's worker): the
# tsan preset runs these, the rest have one thread
set_tests_properties(test_film test_sweep PROPERTIES LABELS threads)
# tests of render/ link the drawing library too
function(td_render_test name)
  td_test(${name})
  target_link_libraries(${name} PRIVATE tdrender)
endfunction()
td_render_test(test_plot)
td_render_test(test_surface)
td_render_test(test_braille)
td_render_test(test_figures)
# the study's parts on disk: hits, misses, damaged and linked files
td_test(test_study_cache)
td_test(test_cli)
# the end-to-end test runs the binary
add_dependencies(test_cli tribodyn)
# bad input, meaningless parameters, output and cache faults, end to end
td_test(test_catalogue)
add_dependencies(test_catalogue tribodyn)
set_tests_properties(test_catalogue PROPERTIES TIMEOUT 600)
# docs/guide.md's preset reference against the key table (TD_SOURCE_DIR finds it)
td_test(test_guide)

# the explorer in a real terminal (tmux)
find_program(TMUX tmux)
if(TMUX)
  add_test(NAME test_tui COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_tui.sh)
  set_tests_properties(test_tui PROPERTIES ENVIRONMENT "TD_BINARY=$<TARGET_FILE:tribodyn>" TIMEOUT 600
                       LABELS threads)
endif()

# tribodyn-mpi against tribodyn (built when MPI is found): the CSVs byte for
# byte, a rank failing alone, signals (label mpi)
if(TARGET tribodyn-mpi)
  add_test(NAME test_mpi COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi.sh)
  set_tests_properties(test_mpi PROPERTIES ENVIRONMENT
    "TD_BINARY=$<TARGET_FILE:tribodyn>;TD_MPI_BINARY=$<TARGET_FILE:tribodyn-mpi>;MPIEXEC=${MPIEXEC_EXECUTABLE}"
    TIMEOUT 600 LABELS mpi)
endif()

# libtribodyn.so exports exactly the functions of the public headers
# (TD_PUBLIC_HEADERS, core/CMakeLists.txt), as core/libtribodyn.map lists them
add_test(NAME test_exports
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_exports.sh ${CMAKE_NM} $<TARGET_FILE:tribodyn_shared>
                 ${PROJECT_SOURCE_DIR}/core/libtribodyn.map ${TD_PUBLIC_HEADERS})

# issue 17, documentation: the man pages and the guide against each command's
# --help, the bash completion driven through COMP_WORDS, and every public
# header compiled on its own as C11 and as C++
add_test(NAME test_completion COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_completion.sh)
set_tests_properties(test_completion PROPERTIES ENVIRONMENT
  "TD_BINARY=$<TARGET_FILE:tribodyn>;TD_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 120)
find_program(GROFF groff)
add_test(NAME test_manpages COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_manpages.sh)
set_tests_properties(test_manpages PROPERTIES ENVIRONMENT
  "TD_BINARY=$<TARGET_FILE:tribodyn>;TD_SOURCE_DIR=${PROJECT_SOURCE_DIR};GROFF=${GROFF}" TIMEOUT 300)
# the public headers (core/CMakeLists.txt defines TD_PUBLIC_HEADERS with the
# install rules; this list stands in until it does)
if(NOT DEFINED TD_PUBLIC_HEADERS)
  set(TD_PUBLIC_HEADERS)
  foreach(h td_status td_params td_preset td_gear td_pwgrid td_mesh td_rheology td_ehl td_film
            td_film_cache td_film_formulas td_cycle td_dynamics td_analysis td_pipeline td_sweep
            td_map td_spectrum td_lyapunov)
    list(APPEND TD_PUBLIC_HEADERS ${PROJECT_SOURCE_DIR}/core/${h}.h)
  endforeach()
endif()
find_program(TD_CXX_FOR_HEADERS NAMES c++ g++ clang++)
add_test(NAME test_headers COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_headers.sh ${TD_PUBLIC_HEADERS})
set_tests_properties(test_headers PROPERTIES ENVIRONMENT
  "CC=${CMAKE_C_COMPILER};CXX=${TD_CXX_FOR_HEADERS};TD_CORE_DIR=${PROJECT_SOURCE_DIR}/core" TIMEOUT 300)
# docs/api.md's examples, compiled as C11 against the library and run: the
# page's code is what a user copies, so it has to build and succeed. The
# examples include <tribodyn/td_NAME.h>, the installed layout: a directory
# "tribodyn" linking to core/ stands in for include/tribodyn here.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/api.md)
file(READ ${PROJECT_SOURCE_DIR}/docs/api.md td_api_md)
# a ; would split the list of examples: kept out while they are listed
string(REPLACE ";" "@TD_SEMICOLON@" td_api_md "${td_api_md}")
string(REGEX MATCHALL "```c\n[^`]*```" td_api_examples "${td_api_md}")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/api_include)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/core ${CMAKE_CURRENT_BINARY_DIR}/api_include/tribodyn SYMBOLIC)
set(td_api_n 0)
foreach(block IN LISTS td_api_examples)
  math(EXPR td_api_n "${td_api_n} + 1")
  string(REGEX REPLACE "^```c\n" "" code "${block}")
  string(REGEX REPLACE "```$" "" code "${code}")
  string(REPLACE "@TD_SEMICOLON@" ";" code "${code}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/api_example_${td_api_n}.c.new "${code}")
  # rewritten only when it changed: a reconfigure does not rebuild them all
  file(COPY_FILE ${CMAKE_CURRENT_BINARY_DIR}/api_example_${td_api_n}.c.new
       ${CMAKE_CURRENT_BINARY_DIR}/api_example_${td_api_n}.c ONLY_IF_DIFFERENT)
  add_executable(api_example_${td_api_n} ${CMAKE_CURRENT_BINARY_DIR}/api_example_${td_api_n}.c)
  target_include_directories(api_example_${td_api_n} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/api_include)
  target_compile_options(api_example_${td_api_n} PRIVATE -pedantic)
  # the shared library: an example that calls a function it does not export fails to link
  target_link_libraries(api_example_${td_api_n} PRIVATE tribodyn_shared)
  add_test(NAME test_api_example_${td_api_n} COMMAND api_example_${td_api_n})
  set_tests_properties(test_api_example_${td_api_n} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "TRIBODYN_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/api_cache")
endforeach()
if(td_api_n LESS 8)
  message(FATAL_ERROR "docs/api.md: ${td_api_n} C examples found, expected one per header group (8)")
endif()
