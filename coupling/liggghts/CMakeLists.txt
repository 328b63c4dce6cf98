# drycoat-liggghts: LIGGGHTS driver with fixes air/drag, frame/rotating, exit/zone, pipe/loop, contact/events and speed/max (links Debian's libliggghts).
add_executable(drycoat-liggghts drycoat_liggghts.cpp fix_air_drag.cpp fix_frame_rotating.cpp fix_exit_zone.cpp fix_pipe_loop.cpp fix_contact_events.cpp fix_speed_max.cpp)
target_link_libraries(drycoat-liggghts PRIVATE drycoat_coupling ${LIGGGHTS_LIBRARY} MPI::MPI_CXX)
# LIGGGHTS' headers are not warning-clean; keep our warnings for our own code only.
set_source_files_properties(drycoat_liggghts.cpp fix_air_drag.cpp fix_frame_rotating.cpp fix_exit_zone.cpp fix_pipe_loop.cpp fix_contact_events.cpp fix_speed_max.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-parameter;-Wno-pedantic")
