# firmware/: the gains of the simulator converted to what PX4, ArduPilot, Betaflight and the DCLIPID C
# module load (parameter tables with names, units, ranges; the conversions both ways; the files), and
# the round-trip check of exported gains through the firmware's own laws. Usable as a library: no
# printing, no command-line knowledge. firmware/dclipid/ is the DCLIPID C99 module itself.
# Depends on io/ (number text, input errors), cost/ (the problem a firmware search narrows) and core/.
add_library(quadtune_firmware STATIC
  parameters.cpp px4_form.cpp px4_file.cpp ardupilot_form.cpp ardupilot_file.cpp betaflight_form.cpp search_space.cpp
  betaflight_file.cpp c_form.cpp c_file.cpp current_parameters.cpp)
target_link_libraries(quadtune_firmware PUBLIC quadtune_io quadtune_cost quadtune_core)
quadtune_text_warnings(quadtune_firmware)
