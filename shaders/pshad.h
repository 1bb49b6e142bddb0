/*
 * pshad.h — the conventional parameters for the space and frequency a
 * solid pattern is computed in, and an optional reference mesh (Pref),
 * as in the Advanced RenderMan tradition:
 *
 *   PSHAD_PARAMS(spacedefault, freqdefault)   in a parameter list:
 *       string shadingspace = spacedefault; float shadingfreq = freqdefault
 *       (and varying point Pref, when USE_PREF is defined non-zero before
 *       this file is included)
 *   DEFAULT_PSHAD_PARAMS                      PSHAD_PARAMS("shader", 1)
 *   GET_PSHAD                                 in the body: declares and
 *       sets point Pshad = shadingfreq * (P, or Pref when given, in
 *       shadingspace) and float dPshad = filterwidthp(Pshad)
 *
 * Built into Sheen; no include directory is needed.
 */

#ifndef PSHAD_H
#define PSHAD_H 1

#include "filterwidth.h"

#ifndef USE_PREF
#define USE_PREF 0
#endif

/* The default of Pref: far from anything, so "not given" is detectable. */
#define UNINITIALIZED_PREF point(-1e10, -1e10, -1e10)

#if USE_PREF

#define PSHAD_PARAMS(spacedefault, freqdefault) \
    varying point Pref = UNINITIALIZED_PREF; \
    string shadingspace = spacedefault; \
    float shadingfreq = freqdefault

#define GET_PSHAD \
    varying point Pshad; \
    if (Pref != UNINITIALIZED_PREF) \
        Pshad = shadingfreq * transform(shadingspace, Pref); \
    else \
        Pshad = shadingfreq * transform(shadingspace, P); \
    float dPshad = filterwidthp(Pshad)

#else

#define PSHAD_PARAMS(spacedefault, freqdefault) \
    string shadingspace = spacedefault; \
    float shadingfreq = freqdefault

#define GET_PSHAD \
    varying point Pshad = shadingfreq * transform(shadingspace, P); \
    float dPshad = filterwidthp(Pshad)

#endif

#define DEFAULT_PSHAD_PARAMS PSHAD_PARAMS("shader", 1)

#endif /* PSHAD_H */
