// What the missing header declares is used below; only the include is
// reported.
#include "material_not_here.h"

surface shiny(float Ka = 1, Kd = 0.1, Ks = 1, roughness = 0.2;
              DECLARE_DEFAULTED_ENVPARAMS;)
{
    normal Nf = faceforward(normalize(N), I);
    Ci = MaterialShinyMetal(Nf, Cs, Ka, Kd, Ks, roughness, ENVPARAMS);
    Oi = Os;
}
