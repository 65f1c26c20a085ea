# cmake --install (GNUInstallDirs) and cpack -G DEB. The programs' rules are
# in app/CMakeLists.txt, the library's and the headers' in core/CMakeLists.txt.
# scripts/check-install checks the installed tree and the package.

# presets by name (app/cli.c cli_preset_dirs finds them from the binary's
# directory: TD_BIN_TO_DATADIR)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tribodyn/presets
        FILES_MATCHING PATTERN "*.ini")

# man pages: every man/*.1 of the source tree, globbed when the install runs
# (a page added since the configure is installed too; none is not an error)
if(IS_ABSOLUTE "${CMAKE_INSTALL_MANDIR}")
  set(TD_MAN1_DIR "${CMAKE_INSTALL_MANDIR}/man1")
else()
  set(TD_MAN1_DIR "\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_MANDIR}/man1")
endif()
install(CODE "
  file(GLOB td_man_pages \"${PROJECT_SOURCE_DIR}/man/*.1\")
  if(td_man_pages)
    file(INSTALL DESTINATION \"${TD_MAN1_DIR}\" TYPE FILE FILES \${td_man_pages})
  endif()
")

# bash completion, where bash-completion looks for it by the command's name
install(FILES ${PROJECT_SOURCE_DIR}/completions/tribodyn OPTIONAL
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
# bash-completion loads a command's file by its name on first use: tribodyn-mpi
# is completed by the same script, through a link
if(TARGET tribodyn-mpi AND EXISTS ${PROJECT_SOURCE_DIR}/completions/tribodyn)
  install(CODE "
    set(td_completions \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/bash-completion/completions\")
    message(STATUS \"Installing: \${td_completions}/tribodyn-mpi -> tribodyn\")
    file(CREATE_LINK tribodyn \"\${td_completions}/tribodyn-mpi\" SYMBOLIC)
  ")
endif()

# documentation (docs/api.md when it is there) and the licence
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/CHANGELOG.md ${PROJECT_SOURCE_DIR}/LICENSE
              ${PROJECT_SOURCE_DIR}/docs/guide.md ${PROJECT_SOURCE_DIR}/docs/model.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/api.md OPTIONAL DESTINATION ${CMAKE_INSTALL_DOCDIR})
# the two example programs, with their CMakeLists.txt and Makefile
install(FILES ${PROJECT_SOURCE_DIR}/examples/enhanced_table1.c ${PROJECT_SOURCE_DIR}/examples/ehl_contact.c
              ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt ${PROJECT_SOURCE_DIR}/examples/Makefile
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)

# ---- pkg-config: tribodyn.pc with the prefix of the install (--prefix P, or
# /usr in the package), which is known only when the install runs
foreach(dir LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${dir}}")
    set(TD_PC_${dir} "${CMAKE_INSTALL_${dir}}")
  else()
    set(TD_PC_${dir} "\${prefix}/${CMAKE_INSTALL_${dir}}")
  endif()
endforeach()
set(TD_PC_PREFIX "@TD_PC_PREFIX@") # left for the install step below
configure_file(${PROJECT_SOURCE_DIR}/cmake/tribodyn.pc.in ${PROJECT_BINARY_DIR}/tribodyn.pc.in @ONLY)
install(CODE "
  set(TD_PC_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
  configure_file(\"${PROJECT_BINARY_DIR}/tribodyn.pc.in\" \"${PROJECT_BINARY_DIR}/tribodyn.pc\" @ONLY)
")
install(FILES ${PROJECT_BINARY_DIR}/tribodyn.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---- the CMake package: find_package(tribodyn) gives tribodyn::tribodyn
include(CMakePackageConfigHelpers)
set(TD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tribodyn)
install(EXPORT tribodynTargets NAMESPACE tribodyn:: DESTINATION ${TD_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tribodynConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/tribodynConfig.cmake INSTALL_DESTINATION ${TD_CMAKE_DIR})
# as the SONAME: before 1.0 a minor release may change the ABI
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(TD_COMPATIBILITY SameMinorVersion)
else()
  set(TD_COMPATIBILITY SameMajorVersion)
endif()
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tribodynConfigVersion.cmake
                                 COMPATIBILITY ${TD_COMPATIBILITY})
install(FILES ${PROJECT_BINARY_DIR}/tribodynConfig.cmake ${PROJECT_BINARY_DIR}/tribodynConfigVersion.cmake
        DESTINATION ${TD_CMAKE_DIR})

# ---- cpack -G DEB: tribodyn_VERSION_amd64.deb, installing to /usr
set(CPACK_PACKAGE_NAME tribodyn)
set(CPACK_PACKAGE_VENDOR "tribodyn maintainers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "spur gear tribo-dynamics with oil film stiffness and damping")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER
    "tribodyn maintainers <maintainers@users.noreply.tribodyn.example>")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# (CPack puts the summary above this long description and indents it; an
# empty line becomes " .")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "tribodyn computes the enhanced spur gear dynamic model of the paper
Effects of oil film stiffness and damping on spur gear dynamics (Nonlinear
Dynamics): involute geometry, mesh stiffness (Ishikawa, ISO 6336, potential
energy), a transient non-Newtonian EHL line-contact solver, the oil film
stiffness and damping along the mesh cycle, and the nonlinear backlash
dynamics with Poincare sections, period detection, sweeps, maps, spectra and
Lyapunov exponents.

The package holds the command-line tool and terminal explorer (tribodyn),
the MPI map and sweep runner (tribodyn-mpi) when it was built, the presets,
the shared library libtribodyn with its headers, pkg-config file and CMake
package, the man pages, the bash completion and the user guide.")
# Depends from dpkg-shlibdeps on every ELF file of the package; libtribodyn
# is itself in the package and the programs link the physics statically, so
# no private library directory is needed
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# what dpkg-shlibdeps cannot see: the 3-D views load Mesa's offscreen GL at
# run time (dlopen, render/td_glctx_osmesa.c); the figures' text wants the
# fonts the tests draw with; tribodyn-mpi is started by mpirun
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libosmesa6")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "fonts-dejavu-core")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "openmpi-bin, bash-completion")
# a shlibs file, so that packages built against libtribodyn depend on this one
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS_POLICY ">=")
include(CPack)
