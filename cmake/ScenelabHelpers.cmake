# Per-target helpers: warnings (optionally as errors) and sanitizers for scenelab's own targets.
function(scenelab_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(SCENELAB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

function(scenelab_target_sanitizers target)
  if(SCENELAB_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${SCENELAB_SANITIZE} -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${SCENELAB_SANITIZE})
  endif()
endfunction()
