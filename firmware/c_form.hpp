// DCLIPID gains and the airframe as the parameters of the C99 reference implementation
// (firmware/dclipid/dclipid.h, `quadtune export --format c`): one FirmwareParameter per scalar of
// dclipid_params_t, named like the C field ("inertia_kg_m2[1]", "inverse_mixer[2][3]"), float32 values
// except the int32 loop dividers and the preset. The controller needs the airframe (mass, inertia,
// J_r, spins, c_T and the mixer inverse from the rotor geometry, rotor speed limits).
#pragma once

#include "firmware/parameters.hpp"
#include "core/airframe.hpp"
#include "core/dclipid_controller.hpp"

namespace quadtune {

ExportPlan ConvertToDclipidC(const DclipidParams& gains, const Airframe& airframe);

}  // namespace quadtune
