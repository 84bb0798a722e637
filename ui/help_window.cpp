#include "ui/panels.h"
#include "ui/shortcuts.h"

namespace vantage::ui {

void drawHelpWindow(ViewState& view) {
  if (!view.showHelp) return;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x * 0.5f, display.y * 0.5f), ImGuiCond_Always,
                          ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(620, 0), ImGuiCond_Always);
  if (ImGui::Begin("Help: shortcuts (F1)", &view.showHelp, ImGuiWindowFlags_NoCollapse)) {
    if (ImGui::BeginTable("shortcuts", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
      for (const Shortcut& s : kShortcuts) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(s.keys);
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(s.action);
      }
      ImGui::EndTable();
    }
    ImGui::TextDisabled("Workflow and sources: docs/authoring-tool.md");
  }
  ImGui::End();
}

}  // namespace vantage::ui
