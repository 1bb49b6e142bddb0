// A header whose own header is missing.
#include "deeper_not_here.h"
color Tint(color c) { return c * TINT_AMOUNT; }
