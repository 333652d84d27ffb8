// A CellPlan shaped like the jet engine's (the planner's constraints, docs/planning.md), built by
// hand so the flow tests need neither meshes nor the planner.
#pragma once

#include "hybridcell/cell/cell_plan.hpp"

namespace hybridcell::cell::test {

enum Jet { kBase, kFan, kShroud, kFrontShaft, kFirstComp, kSecondComp, kRearShaft, kShell, kRearBearing,
           kExhaust, kCover, kThirdComp };

inline CellPlan jet_plan() {
  const char* names[] = {"FRONT SHROUD SAFETY", "MAIN FAN", "SHROUD", "FRONT SHAFT", "FIRST COMPRESSOR",
                         "SECOND COMPRESSOR", "REAR SHAFT", "SHELL", "REAR BEARING", "EXHAUST TURBINE",
                         "COVER", "THIRD COMPRESSOR"};
  CellPlan p;
  for (int i = 0; i < 12; ++i) {
    PartInfo info;
    info.name = names[i];
    info.in_product = i != kThirdComp;
    info.target.position_m = {1.35, 0.35, 0.8 + 0.02 * i};
    info.intake.position_m = {1.3, -0.35, 0.8};
    p.parts.push_back(info);
  }
  p.parts[kFirstComp].pick_warnings = {"the FIRST COMPRESSOR has 12 blades, the SECOND 14"};
  p.parts[kFirstComp].look_alikes = {"SECOND COMPRESSOR"};
  p.parts[kRearBearing].finishing = {"Secure REAR BEARING on the REAR SHAFT by hand"};
  p.base = kBase;
  p.before = {{kBase, kFan},         {kFan, kShroud},          {kShroud, kFrontShaft}, {kShroud, kFirstComp},
              {kFirstComp, kSecondComp}, {kFrontShaft, kRearShaft}, {kSecondComp, kRearShaft},
              {kRearShaft, kShell},  {kShell, kRearBearing},   {kRearBearing, kExhaust}, {kExhaust, kCover}};
  p.sequence = {kBase, kFan, kShroud, kFrontShaft, kFirstComp, kSecondComp, kRearShaft, kShell, kRearBearing,
                kExhaust, kCover};
  return p;
}

}  // namespace hybridcell::cell::test
