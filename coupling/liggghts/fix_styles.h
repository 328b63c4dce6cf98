// drycoat: the LIGGGHTS fix styles of drycoat-liggghts, one line each:
//
//   DRYCOAT_FIX_STYLE("style", Class, stem)
//
// style: the LIGGGHTS style name (`fix ID group style ...`); Class: its class in namespace
// LAMMPS_NS, declared in <stem>.h, defined in <stem>.cpp, documented in <stem>.md.
// Read by drycoat_liggghts.cpp, which includes this file with DRYCOAT_FIX_STYLE defined to
// register every style, and by CMakeLists.txt, which builds <stem>.cpp of every line and
// writes the #include "<stem>.h" lines the driver needs (fix_style_headers.h, in the build
// tree). Adding a fix style: its .h, .cpp and .md, and one line here (CMake re-reads this
// file when it changes). No include guard: each includer defines DRYCOAT_FIX_STYLE first.
DRYCOAT_FIX_STYLE("air/drag", FixAirDrag, fix_air_drag)
DRYCOAT_FIX_STYLE("frame/rotating", FixFrameRotating, fix_frame_rotating)
DRYCOAT_FIX_STYLE("exit/zone", FixExitZone, fix_exit_zone)
DRYCOAT_FIX_STYLE("pipe/loop", FixPipeLoop, fix_pipe_loop)
DRYCOAT_FIX_STYLE("contact/events", FixContactEvents, fix_contact_events)
DRYCOAT_FIX_STYLE("speed/max", FixSpeedMax, fix_speed_max)
DRYCOAT_FIX_STYLE("wall/analytic", FixWallAnalytic, fix_wall_analytic)
DRYCOAT_FIX_STYLE("restart/exact", FixRestartExact, fix_restart_exact)
