/* Transitional: the preprocessor API is public now (gms/pp.h); this
 * forwarder goes when src/init/cmd.c includes "gms/pp.h" itself. */
#include "gms/pp.h"
