// The paper's stereo rig (StereoRigPreset "paper-2015"), for tests.
#pragma once

#include "tcpcal/camera/stereo_rig.h"

namespace tcpcal::testing {

inline const StereoRig& PaperRig() {
  static const StereoRig rig = StereoRigPreset("paper-2015").value();
  return rig;
}

}  // namespace tcpcal::testing
