/* NLopt's C interface, as installed by Debian's libnlopt-dev. */
#include <nlopt.h>
