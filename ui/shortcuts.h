// The keyboard and mouse bindings, listed once for the Help window (docs/authoring-tool.md
// repeats them for the operator).
#pragma once

namespace vantage::ui {

struct Shortcut {
  const char* keys;
  const char* action;
};

inline constexpr Shortcut kShortcuts[] = {
    {"Space", "capture R_ST^0 while aligning (average of the last 0.2 s of sensor samples)"},
    {"Left / Right", "theta_SV -/+ 0.1 deg (tuning)"},
    {"Shift+Left / Right", "theta_SV -/+ 0.01 deg"},
    {"R", "realign (back to the wireframe at R_VW^0)"},
    {"F", "auto-refine: theta_SV fitted to the image edges of the views kept so far"},
    {"Click (aligning)", "centre the clicked cue: sets theta_VW^0"},
    {"Click (tuning)", "pick a wireframe vertex, then click where it is seen (assistant)"},
    {"Shift+Click (tuning)", "a landmark observation for the assistant"},
    {"A", "landmarks mode on / off (after calibration)"},
    {"Click (landmarks mode)", "add a landmark (snaps to a corner within 4 px), or select one"},
    {"Left/Right/Up/Down (landmarks)", "nudge the selected landmark 1 px (Shift: 0.1 px)"},
    {"Delete (landmarks mode)", "delete the selected landmark"},
    {"Esc", "deselect the landmark, drop the suggestions"},
    {"T", "Trace mode on / off: click polylines on building edges for a model of the spot"},
    {"Click (Trace mode)", "add a vertex (snapped per segment to the edge), or select one"},
    {"Drag (Trace mode)", "move the vertex under the cursor"},
    {"Enter, double click (Trace mode)", "end the polyline"},
    {"Backspace (Trace mode)", "delete the polyline's last vertex"},
    {"Delete (Trace mode)", "delete the selected vertex"},
    {"W (Trace mode)", "save the traced model into the spot's folder and add it to its models"},
    {"V", "live verification on / off (tracks the site's landmarks)"},
    {"S", "Site panel on / off: camera, simulator, matcher, models, viewpoint"},
    {"D (verification)", "inject azimuth drift: the matches pull the overlay back"},
    {"P", "play / pause the source"},
    {". (period)", "step one frame (pauses)"},
    {"[ / ]", "playback speed / 2, x 2"},
    {"Home", "seek to the first frame"},
    {"H", "manual head on / off (simulator)"},
    {"I / J / K / L", "manual head: look up / left / down / right"},
    {"U / O", "manual head: tilt left / right (roll)"},
    {"Right drag", "manual head: drag the scene"},
    {"Wheel", "zoom at the cursor"},
    {"Middle drag, Alt+drag", "pan"},
    {"0", "fit the image"},
    {"M", "loupe on / off"},
    {"C", "colour image on / off (off: the grey image the matcher sees)"},
    {"Ctrl+Z / Ctrl+Shift+Z", "undo / redo (Ctrl+Y redoes too)"},
    {"Ctrl+N", "new viewing spot: name, folder, source, camera, models"},
    {"Ctrl+O, Ctrl+S, Ctrl+Shift+S", "open (a file browser), save, save site as"},
    {"Ctrl+E", "export the site file (validated)"},
    {"Ctrl+Q", "quit (asks about unsaved changes)"},
    {"F1", "this help"},
};

}  // namespace vantage::ui
