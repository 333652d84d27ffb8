# Under -fsanitize=address Eigen stops trusting glibc's 16-byte malloc alignment and allocates
# its aligned objects with an offset of its own; Debian's PCL, built without ASan, frees them with
# plain free() ("attempting free on address which was not malloc()-ed", 16 bytes into the block,
# in RandomSampleConsensus::computeModel). ASan's malloc is 16-byte aligned on x86-64 too, so the
# sanitized build keeps the ABI the libraries were built with.
function(hc_sanitized_eigen target)
  target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endfunction()

# Warnings and language level for the project's own targets only; third-party headers are
# included as SYSTEM by their imported targets, so -Werror never trips on them.
function(hc_target_options target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Werror -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wnull-dereference -Wdouble-promotion)
  if(HC_SANITIZE)
    # -Wmaybe-uninitialized stays a warning, as in hc_target_options_relaxed below: here it fired
    # in libstdc++'s std::regex (sim/world) and Boost.Beast's parser (display tests). So does
    # -Wrestrict: with the sanitizers GCC 12 reports an impossible overlap inside libstdc++'s
    # char_traits when a short literal is assigned to a std::string (GCC bug 105329).
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all -Wno-error=maybe-uninitialized
                                             -Wno-error=restrict)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    hc_sanitized_eigen(${target})
  endif()
  if(HC_SANITIZE_THREAD)
    # GCC 12 warns (-Wtsan) that TSan does not model std::atomic_thread_fence, which Boost.Asio
    # uses (the display server and client): a warning to know about, not an error in our code.
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer -Wno-error=tsan)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  endif()
endfunction()

# Same as hc_target_options but without -Wconversion/-Wold-style-cast, for code that must include
# heavy third-party headers (PCL, OMPL) that the compiler does not treat as system headers.
function(hc_target_options_relaxed target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wno-deprecated-declarations)
  if(HC_SANITIZE)
    # GCC 12's sanitizer instrumentation makes -Wmaybe-uninitialized fire inside Boost.Signals2
    # (PCL's grabber headers: boost::optional in slot_meta_group), a false positive the GCC manual
    # warns of for -Werror with sanitizers; it stays a warning here, the unsanitized build keeps it
    # an error.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -Wno-error=maybe-uninitialized -Wno-error=restrict)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    hc_sanitized_eigen(${target})
  endif()
  if(HC_SANITIZE_THREAD)
    # GCC 12 warns (-Wtsan) that TSan does not model std::atomic_thread_fence, which Boost.Asio
    # uses (the display server and client): a warning to know about, not an error in our code.
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer -Wno-error=tsan)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  endif()
endfunction()
