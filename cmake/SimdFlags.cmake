# Chooses the vector instruction set the float32 kernels are compiled for.
#
# Eigen's matrix products run about 3x faster with AVX2+FMA and 4x with AVX-512 than with the
# x86-64 baseline (SSE2), so the choice matters. It is made once, at configure time:
#   BAMDDPG_SIMD=auto      (default) the best set the build machine's CPU runs and the compiler emits,
#                          found by running a probe; the binaries are then correct on this CPU
#                          and on any CPU with the same extensions.
#   BAMDDPG_SIMD=portable  baseline x86-64 only: correct on every x86-64 CPU (use for binaries
#                          that are copied to other machines).
#   BAMDDPG_SIMD=avx2 | avx512  force a set (cross-builds for a known target).
# Every target of the package is compiled with the same flags, because Eigen's inline code must
# agree on alignment and instruction set across translation units.
include(CheckCXXCompilerFlag)

set(BAMDDPG_SIMD "auto" CACHE STRING "Vector instruction set: auto, portable, avx2, avx512")
set_property(CACHE BAMDDPG_SIMD PROPERTY STRINGS auto portable avx2 avx512)

set(_bamddpg_avx2_flags -mavx2 -mfma)
set(_bamddpg_avx512_flags -mavx2 -mfma -mavx512f -mavx512vl -mavx512bw -mavx512dq)

function(_bamddpg_cpu_runs level out_var)
  set(_probe "${CMAKE_BINARY_DIR}/bamddpg_cpu_probe_${level}.cpp")
  if(level STREQUAL "avx512")
    set(_cond "__builtin_cpu_supports(\"avx512f\") && __builtin_cpu_supports(\"avx512vl\") && __builtin_cpu_supports(\"avx512bw\") && __builtin_cpu_supports(\"avx512dq\")")
  else()
    set(_cond "__builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\")")
  endif()
  file(WRITE "${_probe}" "int main() { __builtin_cpu_init(); return (${_cond}) ? 0 : 1; }\n")
  try_run(_run_result _compile_result "${CMAKE_BINARY_DIR}" "${_probe}")
  if(_compile_result AND ("${_run_result}" STREQUAL "0"))
    set(${out_var} TRUE PARENT_SCOPE)
  else()
    set(${out_var} FALSE PARENT_SCOPE)
  endif()
endfunction()

set(BAMDDPG_SIMD_FLAGS "")
set(BAMDDPG_SIMD_CHOSEN "portable")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  if(BAMDDPG_SIMD STREQUAL "auto")
    check_cxx_compiler_flag("-mavx512f -mavx512vl -mavx512bw -mavx512dq" _cxx_has_avx512)
    check_cxx_compiler_flag("-mavx2 -mfma" _cxx_has_avx2)
    _bamddpg_cpu_runs(avx512 _cpu_avx512)
    _bamddpg_cpu_runs(avx2 _cpu_avx2)
    if(_cxx_has_avx512 AND _cpu_avx512)
      set(BAMDDPG_SIMD_CHOSEN "avx512")
    elseif(_cxx_has_avx2 AND _cpu_avx2)
      set(BAMDDPG_SIMD_CHOSEN "avx2")
    endif()
  elseif(BAMDDPG_SIMD MATCHES "^(portable|avx2|avx512)$")
    set(BAMDDPG_SIMD_CHOSEN "${BAMDDPG_SIMD}")
  else()
    message(FATAL_ERROR "BAMDDPG_SIMD must be auto, portable, avx2 or avx512, not '${BAMDDPG_SIMD}'")
  endif()
  if(BAMDDPG_SIMD_CHOSEN STREQUAL "avx512")
    set(BAMDDPG_SIMD_FLAGS ${_bamddpg_avx512_flags})
  elseif(BAMDDPG_SIMD_CHOSEN STREQUAL "avx2")
    set(BAMDDPG_SIMD_FLAGS ${_bamddpg_avx2_flags})
  endif()
endif()
message(STATUS "bamddpg: vector instruction set ${BAMDDPG_SIMD_CHOSEN} (BAMDDPG_SIMD=${BAMDDPG_SIMD})")
