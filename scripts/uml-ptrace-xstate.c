// LD_PRELOAD shim for Debian 12's User-Mode Linux (6.1): lets it set the FP/vector registers of its
// guest processes on hosts whose XSAVE area is larger than the one it was built for.
//
// The UML kernel sets a guest process's FP state with ptrace(PTRACE_SETREGSET, NT_X86_XSTATE) and a
// fixed 2696-byte buffer (x87/SSE/AVX/AVX-512/PKRU). The host kernel accepts PTRACE_SETREGSET for
// NT_X86_XSTATE only with a buffer of exactly its own XSAVE size (arch/x86/kernel/fpu/regset.c,
// xstateregs_set: otherwise EFAULT). On a host with AMX enabled in XCR0 that size is 11008 bytes,
// so UML's first return to a guest process fails ("userspace - ptrace set fp regs failed, errno =
// 14") and it panics ("Attempted to kill init"). Later kernels size the buffer from the host (the
// fix is not in 6.1). PTRACE_GETREGSET with a shorter buffer works (the host truncates).
//
// Here a short PTRACE_SETREGSET NT_X86_XSTATE is passed on with a buffer of the host's size: UML's
// bytes, then zeros, with the header's XSTATE_BV bits cleared for every component that does not lie
// wholly inside UML's bytes, so the host sets those components (AMX tiles) to their initial state,
// which they are in for guest processes (nothing in the guest asks the host for AMX). Every other
// ptrace request goes to glibc's ptrace unchanged.
#define _GNU_SOURCE
#include <cpuid.h>
#include <dlfcn.h>
#include <elf.h>
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ptrace.h>
#include <sys/types.h>
#include <sys/uio.h>

typedef long (*ptrace_function)(int request, pid_t pid, void* addr, void* data);

enum { xsave_header_offset = 512, xsave_first_extended_component = 2 };

static ptrace_function glibc_ptrace;
static size_t host_xstate_bytes;  // the host's NT_X86_XSTATE regset size, learnt on first use
static unsigned char* host_sized_buffer;

// The host's regset size, read back from a PTRACE_GETREGSET with a buffer larger than any XSAVE area.
static size_t read_host_xstate_bytes(pid_t pid) {
  static unsigned char probe[1 << 16];
  struct iovec probe_iov = {probe, sizeof probe};
  if (glibc_ptrace(PTRACE_GETREGSET, pid, (void*)(uintptr_t)NT_X86_XSTATE, &probe_iov) != 0) return 0;
  return probe_iov.iov_len;
}

// XSTATE_BV bits of the components the first `bytes` bytes of a standard-format XSAVE area do not
// hold whole (CPUID leaf 0xD: sub-leaf i gives component i's size in EAX and offset in EBX).
static uint64_t components_beyond(size_t bytes) {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  __cpuid_count(0xd, 0, eax, ebx, ecx, edx);
  const uint64_t user_components = ((uint64_t)edx << 32) | eax;
  uint64_t beyond = 0;
  for (unsigned component = xsave_first_extended_component; component < 64; ++component) {
    if (!(user_components & ((uint64_t)1 << component))) continue;
    unsigned size = 0, offset = 0;
    __cpuid_count(0xd, component, size, offset, ecx, edx);
    if ((size_t)offset + size > bytes) beyond |= (uint64_t)1 << component;
  }
  return beyond;
}

static long set_xstate_with_host_size(pid_t pid, const struct iovec* uml_iov) {
  if (host_xstate_bytes == 0) {
    host_xstate_bytes = read_host_xstate_bytes(pid);
    if (host_xstate_bytes == 0) return -1;  // errno from the probe
    // Zeroed once: only the head UML passes is copied in on each call, the tail stays zero.
    host_sized_buffer = calloc(1, host_xstate_bytes);
    if (host_sized_buffer == NULL) {
      host_xstate_bytes = 0;
      errno = ENOMEM;
      return -1;
    }
  }
  if (uml_iov->iov_len >= host_xstate_bytes || uml_iov->iov_len < xsave_header_offset + 8)
    return glibc_ptrace(PTRACE_SETREGSET, pid, (void*)(uintptr_t)NT_X86_XSTATE, (void*)uml_iov);
  memcpy(host_sized_buffer, uml_iov->iov_base, uml_iov->iov_len);
  uint64_t xstate_bv;
  memcpy(&xstate_bv, host_sized_buffer + xsave_header_offset, sizeof xstate_bv);
  // CPUID traps to the hypervisor in a virtual machine, and UML sets the FP state on every switch
  // into a guest process: the mask is worked out once per buffer size, not on every call.
  static size_t masked_for_bytes;
  static uint64_t beyond_mask;
  if (masked_for_bytes != uml_iov->iov_len) {
    beyond_mask = components_beyond(uml_iov->iov_len);
    masked_for_bytes = uml_iov->iov_len;
  }
  xstate_bv &= ~beyond_mask;
  memcpy(host_sized_buffer + xsave_header_offset, &xstate_bv, sizeof xstate_bv);
  struct iovec host_iov = {host_sized_buffer, host_xstate_bytes};
  return glibc_ptrace(PTRACE_SETREGSET, pid, (void*)(uintptr_t)NT_X86_XSTATE, &host_iov);
}

long ptrace(enum __ptrace_request request, ...) {
  va_list args;
  va_start(args, request);
  const pid_t pid = va_arg(args, pid_t);
  void* const addr = va_arg(args, void*);
  void* const data = va_arg(args, void*);
  va_end(args);
  if (glibc_ptrace == NULL) glibc_ptrace = (ptrace_function)dlsym(RTLD_NEXT, "ptrace");
  if (request == PTRACE_SETREGSET && (uintptr_t)addr == NT_X86_XSTATE)
    return set_xstate_with_host_size(pid, (const struct iovec*)data);
  return glibc_ptrace(request, pid, addr, data);
}
