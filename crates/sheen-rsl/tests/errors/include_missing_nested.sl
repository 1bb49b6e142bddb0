#include "include_missing_nested.h"
surface s()
{
    Ci = Tint(Cs);
}
