// The user actions that need the view's state as well as the session, each defined once:
// the menu, the key and the button call these. The others are the session's own actions
// (session.trySave(), session.source().togglePlay(), session.landmarks().toggleMode()...).
#pragma once

#include "core/authoring/authoring_session.h"
#include "ui/view_state.h"

namespace vantage::ui {

// V, View > Verification and the Verify / Hide verification / Back to landmarks buttons:
// shows or hides the verification view; showing it starts the tracking when it does not
// run yet.
void toggleVerification(AuthoringSession& session, ViewState& view);
// Start tracking / Restart with the site: (re)starts the tracking with the current site;
// why it cannot becomes a message.
void startVerification(AuthoringSession& session);
// S, View > Site panel and the Source panel's Site... button: shows or hides the Site panel
// (shown, the keyboard goes to its field of view).
void toggleSitePanel(ViewState& view);
// D and the Inject button: the view's amount of azimuth drift.
void injectDrift(AuthoringSession& session, const ViewState& view);
// F and the Auto-refine button: theta_SV (or, with view.refineWholeMounting, the whole
// mounting) fitted to the image edges of the views kept so far; why it cannot start becomes
// a message.
void autoRefine(AuthoringSession& session, const ViewState& view);
// A, View > Landmarks mode and the Landmarks panel's checkbox: landmarks mode on or off (on,
// Trace mode goes off).
void toggleLandmarksMode(AuthoringSession& session);
// T, View > Trace mode and the Trace panel's checkbox: Trace mode on or off (on, landmarks
// mode goes off: a click does one thing).
void toggleTraceMode(AuthoringSession& session);
// 0 and View > Fit image.
void fitImage(ViewState& view);

}  // namespace vantage::ui
