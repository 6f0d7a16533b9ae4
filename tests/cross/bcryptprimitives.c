/* Test-only: Wine 8.0 has no bcryptprimitives.dll, whose ProcessPrng Rust's standard library imports (since Rust
 * 1.78, for its hash seeds); Windows 10 and later have it. Built with MinGW into the project's own wine prefix,
 * this gives wine one, from RtlGenRandom (advapi32's SystemFunction036). It never ships in an FMU. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length) {
    while (length > 0) {
        ULONG chunk = length > 0x7fffffff ? 0x7fffffff : (ULONG)length;
        if (!SystemFunction036(data, chunk)) {
            return FALSE;
        }
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
