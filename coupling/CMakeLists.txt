# drycoat coupling library: OpenFOAM field -> particles (sampling, frames, drag); rotating DEM frames.
add_library(drycoat_coupling
  src/drag_law.cpp src/drag_integrator.cpp src/tet_mesh.cpp src/locator.cpp
  src/interpolation.cpp src/sampler.cpp src/openfoam_case.cpp src/rotating_frame.cpp)
target_include_directories(drycoat_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(drycoat_coupling PUBLIC VTK::IOGeometry VTK::CommonCore VTK::CommonDataModel)
set_target_properties(drycoat_coupling PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(liggghts)
