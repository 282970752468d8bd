// The integrators a render can use (gr.render's options.integrator, _core.IntegratorKind;
// docs/integrators.md): Whitted (whitted.h), path (path.h), path with a caustic photon
// map (photon.h), bidirectional path tracing (bdpt.h), Metropolis light transport over it
// (mlt.h) and radiosity (radiosity.h).
#pragma once

namespace rt {

enum class IntegratorKind : int { Whitted = 0, Path = 1, Photon = 2, Bdpt = 3, Mlt = 4, Radiosity = 5 };

}  // namespace rt
