// Included once per FMU binary, by its entry file (fmi2_entry.cpp.in, fmi3_entry.cpp.in).
#pragma once

#if defined(__linux__)
// The C++ destructors of this library's static objects are registered with __cxa_atexit under
// this library's __dso_handle; GCC's crtbeginS runs them (__cxa_finalize) when the library is
// unloaded, but the Zig toolchain that builds the shipped binaries links no crtbeginS, so they
// would stay registered and run at the process's exit, after an importer's dlclose unmapped
// them (a crash at exit). Running them here, at unload, is what crtbeginS does; a second call
// finds nothing left to run.
extern "C" void* __dso_handle;
extern "C" void __cxa_finalize(void*);
__attribute__((destructor)) static void wriggle_run_static_destructors() { __cxa_finalize(&__dso_handle); }
#endif
