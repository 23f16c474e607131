#include "FrameStatistics.h"

namespace meray
{

void ListFrameStatistics(const FrameStatistics& s, std::vector<NamedStatistic>& out)
{
  auto count = [&out](const char* name, double value)
  { out.push_back({ name, StatisticKind::Count, value }); };
  auto seconds = [&out](const char* name, double value)
  { out.push_back({ name, StatisticKind::Seconds, value }); };
  auto flag = [&out](const char* name, bool value)
  { out.push_back({ name, StatisticKind::Flag, value ? 1.0 : 0.0 }); };
  count("rays", s.Rays);
  count("entries", s.Entries);
  count("steps", s.Steps);
  count("lost_rays", s.LostRays);
  count("missing_rays", s.MissingRays);
  count("reentries", s.Reentries);
  count("overlaps", s.Overlaps);
  count("front_faces", s.FrontFaces);
  count("cell_pieces", s.CellPieces);
  count("inverse_map_failures", s.InverseMapFailures);
  count("predicates", s.Predicates.Evaluations);
  count("exact_predicates", s.Predicates.ExactCalls);
  count("symbolic_ties", s.Predicates.SymbolicTies);
  count("refined_values", s.Predicates.RefinedValues);
  count("visible_cells", s.VisibleCells);
  flag("rebuilt_visible_cells", s.RebuiltVisibility);
  flag("transformed_points", s.TransformedPoints);
  flag("updated_face_cache", s.UpdatedFaceCache);
  out.push_back(
    { "declined_record_bytes", StatisticKind::Bytes, static_cast<double>(s.DeclinedRecordBytes) });
  count("eye_cell", s.EyeCell);
  out.push_back({ "walk", StatisticKind::Text, 0.0, WalkPathName(s.Walk) });
  out.push_back(
    { "scalar_walk_reason", StatisticKind::Text, 0.0, ScalarWalkReasonName(s.ScalarReason) });
  const VectorWalkStatistics& v = s.Vector;
  count("vector_lanes", v.Lanes);
  count("vector_iterations", v.Iterations);
  count("vector_steps", v.Steps);
  count("vector_exact_steps", v.ExactSteps);
  count("vector_refined_values", v.RefinedValues);
  count("vector_hand_backs.left_cells", v.LeftCells);
  count("vector_hand_backs.lost", v.Lost);
  count("vector_hand_backs.opaque", v.Opaque);
  count("vector_hand_backs.budget", v.Budget);
  count("vector_hand_backs.entry_ahead", v.EntryAhead);
  count("vector_hand_backs.depth_limit", v.DepthLimit);
  static const char* const integrated[] = { "vector_integrations.lanes",
    "vector_integrations.zero_length", "vector_integrations.new_piece",
    "vector_integrations.thick", "vector_integrations.other_integrator" };
  static_assert(sizeof(integrated) / sizeof(integrated[0]) ==
      sizeof(v.Integrations) / sizeof(v.Integrations[0]),
    "a name per LaneIntegrationReason");
  for (int k = 0; k < 5; ++k)
  {
    count(integrated[k], v.Integrations[k]);
  }
  seconds("seconds.view", s.ViewSeconds);
  seconds("seconds.setup", s.SetupSeconds);
  seconds("seconds.visibility", s.VisibilitySeconds);
  seconds("seconds.front_faces", s.FrontFaceSeconds);
  seconds("seconds.rays", s.RaySeconds);
  seconds("seconds.missing_rays", s.MissingRaySeconds);
  out.push_back({ "bytes.entry_lists", StatisticKind::Bytes, static_cast<double>(s.EntryBytes) });
}

} // namespace meray
