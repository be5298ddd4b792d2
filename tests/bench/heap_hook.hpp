// Counting heap allocations: this executable replaces malloc, calloc,
// realloc, free and the aligned allocators by thin wrappers around glibc's
// own (__libc_malloc & co., the documented way to replace malloc), so that
// every allocation, C++ or C (SUNDIALS), is counted. Not in sanitizer
// builds, where the sanitizer owns malloc: Available() is then false.
#pragma once

namespace tra::bench::heap_hook {

bool Available();
long Calls();
long LiveBytes();
long PeakBytes();
void ResetPeak();

}  // namespace tra::bench::heap_hook
