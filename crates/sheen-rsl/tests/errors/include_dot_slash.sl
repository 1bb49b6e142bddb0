#include "./broken.h"
surface s()
{
    Ci = Cs * gain();
}
