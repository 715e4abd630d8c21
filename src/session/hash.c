// SHA-256 of the embedded texts: the network loader's (nettle) when this build has it, else
// none (the writer then writes an empty hash and the reader does not check).
#include "session.h"

#ifdef QT_HAVE_NN
#include "nn/load.h"

bool sess_sha256(const void *data, size_t len, char hex[65]) {
    nn_sha256_hex(data, len, hex);
    return true;
}
#else
bool sess_sha256(const void *data, size_t len, char hex[65]) {
    (void)data;
    (void)len;
    hex[0] = '\0';
    return false;
}
#endif
