// The object builders of the synthetic room (eval/synth/synth_room.h): furniture, props and
// structure slabs as textured primitive assemblies in their own frame (origin at the centre of
// the footprint, base at z = 0, front facing +y). Sizes and materials are drawn from `rng`.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "eval/synth/synth_random.h"
#include "eval/synth/synth_room.h"

namespace rio10 {

// NYU40 ids of the labels used (the global class ids of every output).
inline constexpr int kNyuWall = 1, kNyuFloor = 2, kNyuCabinet = 3, kNyuBed = 4, kNyuChair = 5,
                     kNyuSofa = 6, kNyuTable = 7, kNyuDoor = 8, kNyuWindow = 9, kNyuPicture = 11,
                     kNyuShelves = 15, kNyuPillow = 18, kNyuFloorMat = 20, kNyuCeiling = 22,
                     kNyuBox = 29, kNyuLamp = 35, kNyuOtherFurniture = 39, kNyuOtherProp = 40;

// An object of `surface` with its local box; instance id and pose are set by the room.
SynthObject MakeSynthObject(std::string label, int global_id, ObjectSymmetry symmetry,
                            SynthSurface surface);

struct SynthBed {
  SynthObject bed;
  double width_m = 0, length_m = 0, top_z_m = 0;  // the mattress top the blanket lies on
};
struct SynthSofa {
  SynthObject sofa;
  double seat_depth_m = 0;
};

SynthObject MakeTable(const SynthAtlas& atlas, SynthRng& rng);
SynthObject MakeChair(const SynthAtlas& atlas, SynthRng& rng);
SynthBed MakeBed(const SynthAtlas& atlas, SynthRng& rng);
SynthObject MakePillow(const SynthAtlas& atlas);
SynthSofa MakeSofa(const SynthAtlas& atlas, SynthRng& rng);
SynthObject MakeCabinet(const SynthAtlas& atlas, SynthRng& rng);
// A tall wardrobe with two doors (the object of the large change in re-scans).
SynthObject MakeWardrobe(const SynthAtlas& atlas, SynthRng& rng);
SynthObject MakeShelf(const SynthAtlas& atlas, SynthRng& rng);
SynthObject MakeBin(const SynthAtlas& atlas);
SynthObject MakeLamp(const SynthAtlas& atlas);
SynthObject MakeBox(const SynthAtlas& atlas, double edge_m);
SynthObject MakeRug(const SynthAtlas& atlas, SynthRng& rng);
// Wall-mounted flat items (door, window, picture): thin in local y, front facing +y.
SynthObject MakeWallItem(const SynthAtlas& atlas, std::string label, int global_id, double width_m,
                         double height_m, double thickness_m, SynthMaterial material);

// Structure slabs (0.1 m thick, 0.1 m beyond the room on every side): the floor's material is
// drawn from `rng`; a wall's back is at local y = -0.1.
SynthObject MakeFloorSlab(const SynthAtlas& atlas, SynthRng& rng, double size_x_m, double size_y_m);
SynthObject MakeCeilingSlab(const SynthAtlas& atlas, double size_x_m, double size_y_m);
SynthObject MakeWallSlab(const SynthAtlas& atlas, double length_m, double height_m, bool accent);

// The blanket's surface in its object frame for a deformation seed (wrinkles differ per seed).
SynthSurface MakeBlanketSurface(const SynthAtlas& atlas, const Eigen::Vector2d& size_m,
                                std::uint64_t deformation_seed);

}  // namespace rio10
