# The layers of the code (docs/architecture.md, "Layers"): each library compiles against a
# folder of links to exactly the source folders and headers it may include, and not against the
# repository root, so an include that points up or sideways fails to compile. Only tests,
# benchmarks and fuzzers see the whole tree.
#
#   geometry -> dynamics -> experiment -> {storage, analysis} -> jobs -> {server, client}
#
# (analysis needs nothing of the engine; jobs is the job database both edwardsd and the command
# line use; proto_convert, the API's conventions, sits on experiment.)
set(EDWARDS_LAYER_geometry engine/geometry)
set(EDWARDS_LAYER_dynamics ${EDWARDS_LAYER_geometry} engine/dynamics)
set(EDWARDS_LAYER_experiment ${EDWARDS_LAYER_dynamics} engine/experiment engine/version.h)
set(EDWARDS_LAYER_analysis engine/analysis)
set(EDWARDS_LAYER_storage ${EDWARDS_LAYER_experiment} storage)
set(EDWARDS_LAYER_proto_convert ${EDWARDS_LAYER_experiment} proto/metadata_text.h
    proto/tap_convert.h)
set(EDWARDS_JOBS_HEADERS server/job.h server/store.h server/job_folder.h server/merge.h
    server/identity_hash.h server/job_run_store.h)
set(EDWARDS_LAYER_jobs ${EDWARDS_LAYER_storage} ${EDWARDS_LAYER_analysis} ${EDWARDS_JOBS_HEADERS})
set(EDWARDS_LAYER_server ${EDWARDS_LAYER_storage} ${EDWARDS_LAYER_analysis}
    ${EDWARDS_LAYER_proto_convert} server)
set(EDWARDS_LAYER_client ${EDWARDS_LAYER_jobs} ${EDWARDS_LAYER_proto_convert} client)

# edwards_layer(TARGET LAYER): TARGET compiles against the include folder of LAYER.
function(edwards_layer target layer)
  if(NOT DEFINED EDWARDS_LAYER_${layer})
    message(FATAL_ERROR "edwards_layer: no layer '${layer}'")
  endif()
  set(root ${CMAKE_BINARY_DIR}/layers/${layer})
  set(paths ${EDWARDS_LAYER_${layer}})
  list(REMOVE_DUPLICATES paths)
  foreach(path ${paths})
    set(link ${root}/${path})
    if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${path})
      message(FATAL_ERROR "edwards_layer ${layer}: ${path} does not exist")
    endif()
    # A header inside a folder that is linked whole needs no link of its own.
    get_filename_component(folder ${path} DIRECTORY)
    list(FIND paths "${folder}" whole)
    if(whole GREATER -1)
      continue()
    endif()
    if(NOT IS_SYMLINK ${link})
      get_filename_component(parent ${link} DIRECTORY)
      file(MAKE_DIRECTORY ${parent})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${path} ${link} SYMBOLIC)
    endif()
  endforeach()
  target_include_directories(${target} PRIVATE ${root})
endfunction()
