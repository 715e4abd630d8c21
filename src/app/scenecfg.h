// The renderer's scene description filled from a config: the render section, the model, the
// initial state, the references, the scenario's references for the fixed camera, the ground,
// the pad and the target. The renderer sees none of the config or the SimDef; this is where
// they meet.
#pragma once

#include "config/config.h"
#include "render/scene.h"

// the scene settings of cfg (after cfg_finish).
SceneDesc scenecfg_desc(const Config *cfg);
