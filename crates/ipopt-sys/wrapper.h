/* The C interface of Ipopt, as installed by Debian's coinor-libipopt-dev. */
#include <IpStdCInterface.h>
