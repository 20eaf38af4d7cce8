# mojo_studio_core: the Studio's state, documents, scene building, render jobs, worker and command
# registry (no window code; used by mojo-studio, `mojo render` and the tests). mojo-studio: the
# GLFW + Dear ImGui application.
add_library(mojo_studio_core STATIC studio_settings.cpp studio_model.cpp clip_document.cpp
            scene_builder.cpp render_job.cpp history_edit.cpp studio_export.cpp
            export_request.cpp studio_export_dialog.cpp
            command_registry.cpp prediction_worker.cpp studio_app.cpp studio_ui.cpp
            ui_controls.cpp ui_timeline.cpp studio_commands.cpp studio_run.cpp
            take_session.cpp studio_take.cpp)
target_include_directories(mojo_studio_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mojo_studio_core PRIVATE MOJO_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(mojo_studio_core PUBLIC mojo_render mojo_model glfw PRIVATE nlohmann_json::nlohmann_json
                      mojo_warnings)

add_executable(mojo-studio main.cpp)
target_link_libraries(mojo-studio PRIVATE mojo_studio_core glfw mojo_warnings)
