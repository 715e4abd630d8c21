// SHA-256 of the embedded texts: nettle when this build has it, else none (the reader then
// does not check, and the writer writes an empty hash).
#include "session.h"

#ifdef QT_HAVE_NETTLE
#include <nettle/sha2.h>

bool sess_sha256(const void *data, size_t len, char hex[65]) {
    struct sha256_ctx ctx;
    uint8_t digest[SHA256_DIGEST_SIZE];
    sha256_init(&ctx);
    sha256_update(&ctx, len, data);
    sha256_digest(&ctx, sizeof digest, digest);
    static const char digits[] = "0123456789abcdef";
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++) {
        hex[2 * i] = digits[digest[i] >> 4];
        hex[2 * i + 1] = digits[digest[i] & 15];
    }
    hex[64] = '\0';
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
