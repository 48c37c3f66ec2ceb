# Installation and Debian packages (docs/flight.md "Installing"):
#   cmake --install BUILD [--prefix /usr]       binaries, data, documentation, the systemd unit
#   (cd BUILD && cpack -G DEB)                  hfc-flight_<v>_<arch>.deb, and hfc-workbench_... from a full build
# Two components: `flight` (hfc-fly, the airframe models, missions and
# scenarios it flies, the vehicle's systemd unit, the flight docs) depends on
# nothing of the design side; `workbench` (hfc-design, hfc-campaign, the specs
# and reference data, the design docs) depends on hfc-flight.
include(GNUInstallDirs)
set(HFC_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/hfc)

install(TARGETS hfc-fly RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT flight)
# The scenarios name their model and missions relative to themselves (../helion/model.json): the layout is kept.
install(DIRECTORY data/helion data/synthetic_coupled data/missions data/scenarios DESTINATION ${HFC_DATA_INSTALL_DIR} COMPONENT flight)
install(FILES flight/deploy/hfc-vehicle@.service DESTINATION lib/systemd/system COMPONENT flight)
install(FILES README.md flight/README.md docs/flight.md docs/gain-set.md docs/model-format.md DESTINATION ${CMAKE_INSTALL_DOCDIR}/flight
        COMPONENT flight)
if(NOT HFC_FLIGHT_ONLY)
  install(TARGETS hfc-design hfc-campaign RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT workbench)
  install(DIRECTORY data/formation data/gainsets data/campaigns data/reference DESTINATION ${HFC_DATA_INSTALL_DIR} COMPONENT workbench)
  install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/workbench COMPONENT workbench)
endif()

set(CPACK_PACKAGE_NAME hfc)
set(CPACK_PACKAGE_VENDOR "hfc")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "hfc maintainers <hfc@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Hybrid formation control of unmanned helicopters")
set(CPACK_GENERATOR DEB)
# The packages install where this build would: hfc-design has its data folder
# compiled in (CMAKE_INSTALL_FULL_DATADIR), so configure packaging builds with
# -DCMAKE_INSTALL_PREFIX=/usr.
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # Depends from the binaries' shared libraries (dpkg-shlibdeps)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FLIGHT_PACKAGE_NAME hfc-flight)
set(CPACK_COMPONENT_FLIGHT_DESCRIPTION "hfc onboard flight program: the hybrid stack, SIL helicopters, scenarios and the vehicle's systemd unit")
set(CPACK_DEBIAN_WORKBENCH_PACKAGE_NAME hfc-workbench)
set(CPACK_COMPONENT_WORKBENCH_DESCRIPTION "hfc design workbench: H-infinity design, formation abstraction, gain-set export, campaigns")
set(CPACK_DEBIAN_WORKBENCH_PACKAGE_DEPENDS "hfc-flight (= ${PROJECT_VERSION})")
if(HFC_FLIGHT_ONLY)
  set(CPACK_COMPONENTS_ALL flight)
else()
  set(CPACK_COMPONENTS_ALL flight workbench)
endif()
include(CPack)
