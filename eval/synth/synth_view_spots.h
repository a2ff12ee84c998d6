// The view spots of a synthetic room (SynthViewSpot in eval/synth/synth_room.h): places every
// camera path visits, each with a floor corridor to the walk ellipse that furniture keeps clear.
#pragma once

#include "eval/synth/synth_placer.h"
#include "eval/synth/synth_random.h"
#include "eval/synth/synth_room.h"

namespace rio10 {

// Each on its own wall near the wall's middle (so that a corridor along the wall's normal
// reaches the walk ellipse): the wardrobe (placed here; removed or moved far in every re-scan)
// and a plain stretch of wall (not the accent wall), seen from about 1 m. Called before windows
// and pictures so that those keep off them.
void AddWallViewSpots(SynthRoom& room, SynthPlacer& placer, SynthRng& rng, int accent_wall);

// Close-ups of up to two pieces of furniture against the walls (shelves first: books are the
// most textured), each with a corridor from its front to the walk ellipse.
void AddCloseUpViewSpots(SynthRoom& room, const SynthPlacer& placer, SynthRng& rng);

}  // namespace rio10
