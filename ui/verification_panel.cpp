#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/runtime/observation_reason.h"
#include "core/util/message_text.h"
#include "ui/actions.h"
#include "ui/panels.h"

namespace vantage::ui {

namespace {

struct Row {
  int id = 0;
  std::string label;
  const LandmarkObservation* obs = nullptr;
};

double sortKey(const Row& r, int column) {
  const LandmarkObservation& o = *r.obs;
  switch (column) {
    case 0:
      return r.id;
    case 1:
      return static_cast<double>(o.state);
    case 2:
      return o.match.similarity;
    default:
      return o.reliable ? o.residualPx : 1e9;
  }
}

void plot(const char* label, const std::vector<float>& values, const char* overlay, ImVec2 size) {
  if (values.empty()) return;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  const float pad = std::max(0.05f, 0.1f * (*hi - *lo));
  ImGui::PlotLines(label, values.data(), static_cast<int>(values.size()), 0, overlay, *lo - pad,
                   *hi + pad, size);
}

}  // namespace

void VerificationPanel::draw(AuthoringSession& session, ViewState& view, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::Begin("Verification", nullptr,
               ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  if (!session.isOpen()) {
    ImGui::End();
    return;
  }
  VerificationRun& run = session.verification();
  if (!run.running()) {
    if (ImGui::Button("Start tracking the landmarks")) startVerification(session);
  } else if (ImGui::Button("Stop")) {
    run.stop();
  } else {
    ImGui::SameLine();
    if (ImGui::Button("Restart with the site")) startVerification(session);
  }
  ImGui::SameLine();
  if (ImGui::Button("Back to landmarks [V]")) toggleVerification(session, view);
  if (!run.running()) {
    ImGui::TextWrapped(
        "Tracks the site's enabled landmarks on the source with the runtime's DriftCompensator "
        "(live mode, its own thread) and shows the matches and the correction.");
    ImGui::End();
    return;
  }

  ImGui::Checkbox("corrected overlay", &view.drawCorrected);
  ImGui::SameLine();
  ImGui::Checkbox("uncorrected (orange)", &view.drawUncorrected);
  ImGui::SetNextItemWidth(120);
  ImGui::SliderFloat("##inject", &view.injectDriftDeg, -3.0f, 3.0f, "%.2f deg");
  ImGui::SameLine();
  if (ImGui::Button("Inject azimuth drift [D]")) injectDrift(session, view);

  const LiveVerification& v = run.live();
  const DriftCorrection c = v.correction();
  const CompensatorStats st = v.stats();
  ImGui::Text("correction az %+.3f pitch %+.3f roll %+.3f deg", c.azimuthDeg, c.pitchDeg,
              c.rollDeg);
  ImGui::Text("%d landmarks; frames %lld matched, %lld dropped, %lld updates", v.landmarkCount(),
              static_cast<long long>(st.framesProcessed), static_cast<long long>(st.framesDropped),
              static_cast<long long>(st.updates));

  // The plots: the correction, and with truth the registration error.
  std::vector<float> corr, errU, errC;
  for (const VerificationSample& s : v.history()) {
    corr.push_back(static_cast<float>(s.correction.azimuthDeg));
    if (s.uncorrected && s.corrected) {
      errU.push_back(static_cast<float>(s.uncorrected->meanPx));
      errC.push_back(static_cast<float>(s.corrected->meanPx));
    }
  }
  const float plotW = ImGui::GetContentRegionAvail().x;
  char text[96];
  std::snprintf(text, sizeof text, "correction az %+.3f deg", corr.empty() ? 0.0f : corr.back());
  plot("##corr", corr, text, ImVec2(plotW, 50));
  if (!errU.empty()) {
    std::snprintf(text, sizeof text, "error without correction %.2f px", errU.back());
    plot("##errU", errU, text, ImVec2(plotW, 45));
    std::snprintf(text, sizeof text, "error with correction %.2f px", errC.back());
    plot("##errC", errC, text, ImVec2(plotW, 45));
  }

  const std::optional<FrameResult>& r = v.lastResult();
  if (!r) {
    ImGui::TextDisabled("waiting for the matcher...");
    ImGui::End();
    return;
  }
  ImGui::Text("last frame: %d visible, %d reliable, %d used%s%s, %.0f us", r->visible, r->reliable,
              r->used, r->updated ? ", updated" : "", r->reacquiring ? ", re-acquiring" : "",
              r->costUs);
  if (const std::string advice = searchWindowAdvice(*r, v.options()); !advice.empty())
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "%s", advice.c_str());
  // Landmarks on things that move: their score changed over the run (export says so too).
  ImGui::PushTextWrapPos(0.0f);
  for (const SiteWarning& w : run.shownScoreWarnings())
    ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "%s", terminalSafe(w.message).c_str());
  ImGui::PopTextWrapPos();
  std::vector<Row> rows;
  for (const LandmarkObservation& o : r->landmarks) {
    const Landmark* lm = session.landmarks().find(o.id);
    rows.push_back({o.id, lm ? lm->label : "?", &o});
  }
  // Why each landmark in view was not used, in words (the table's state column in short).
  ImGui::PushTextWrapPos(0.0f);
  for (const Row& row : rows) {
    const LandmarkObservation& o = *row.obs;
    if (o.state == ObservationState::kUsed || o.state == ObservationState::kOutOfView) continue;
    ImGui::TextColored(ImVec4(0.85f, 0.85f, 0.6f, 1.0f), "%s: %s", terminalSafe(row.label).c_str(),
                       observationReason(o, v.options()).c_str());
  }
  ImGui::PopTextWrapPos();
  const ImGuiTableFlags flags = ImGuiTableFlags_Sortable | ImGuiTableFlags_RowBg |
                                ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_ScrollY;
  if (ImGui::BeginTable("matches", 5, flags, ImVec2(0, 0))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("landmark", ImGuiTableColumnFlags_DefaultSort, 0, 0);
    ImGui::TableSetupColumn("state", 0, 0, 1);
    ImGui::TableSetupColumn("score", 0, 0, 2);
    ImGui::TableSetupColumn("resid px", 0, 0, 3);
    ImGui::TableSetupColumn("resid deg", 0, 0, 4);
    ImGui::TableHeadersRow();
    if (ImGuiTableSortSpecs* specs = ImGui::TableGetSortSpecs(); specs && specs->SpecsCount > 0) {
      const ImGuiTableColumnSortSpecs& s = specs->Specs[0];
      const int column =
          static_cast<int>(s.ColumnUserID) == 4 ? 3 : static_cast<int>(s.ColumnUserID);
      const bool ascending = s.SortDirection == ImGuiSortDirection_Ascending;
      std::stable_sort(rows.begin(), rows.end(), [&](const Row& a, const Row& b) {
        return ascending ? sortKey(a, column) < sortKey(b, column)
                         : sortKey(a, column) > sortKey(b, column);
      });
    }
    for (const Row& row : rows) {
      const LandmarkObservation& o = *row.obs;
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::Text("%s", terminalSafe(row.label).c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(observationStateName(o.state));
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("%s", observationReason(o, v.options()).c_str());
      ImGui::TableNextColumn();
      if (o.visible) ImGui::Text("%.3f", o.match.similarity);
      ImGui::TableNextColumn();
      if (o.reliable) ImGui::Text("%.2f", o.residualPx);
      ImGui::TableNextColumn();
      if (o.reliable) ImGui::Text("%.4f", run.residualDeg(o.residualPx));
    }
    ImGui::EndTable();
  }
  ImGui::End();
}

}  // namespace vantage::ui
