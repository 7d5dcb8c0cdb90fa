// `edwards submit | status | watch | list | cancel | taps`: jobs on edwardsd
// (server/README.md).
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "client/commands.h"
#include "client/server_client.h"
#include "edwards/v1/edwards.grpc.pb.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/sweep.h"
#include "engine/experiment/tap_csv.h"
#include "proto/tap_convert.h"

namespace edwards::cli {
namespace {

std::string job_name(const std::string& id) {
  return id.rfind("jobs/", 0) == 0 ? id : "jobs/" + id;
}

// protobuf's JSON mapping, as the HTTP gateway prints it (indented, or one line).
std::string to_json(const google::protobuf::Message& m, bool indent = true) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  options.add_whitespace = indent;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(m, &out, options);
  return out;
}

void print_job(const v1::Job& j) {
  std::printf("%s  %s  %s  %d/%d taps", j.name().c_str(), j.scene_name().c_str(),
              v1::Job::State_Name(j.state()).c_str(), j.taps_done(), j.taps_total());
  const v1::Summary& s = j.summary();
  if (s.n() >= 2) {
    std::printf("  phi %.6f +- %.6f  std %.6f", s.mean(),
                0.5 * (s.mean_ci95().hi() - s.mean_ci95().lo()), s.std());
  } else if (s.n() == 1) {
    std::printf("  phi %.6f", s.mean());
  }
  if (!j.error_message().empty()) std::printf("  error: %s", j.error_message().c_str());
  std::printf("\n");
}

v1::Job get_job(v1::Jobs::Stub& jobs, const std::string& id) {
  grpc::ClientContext context;
  v1::GetJobRequest request;
  request.set_name(job_name(id));
  v1::Job job;
  const grpc::Status status = jobs.GetJob(&context, request, &job);
  if (!status.ok()) fail(context, status);
  return job;
}

std::string read_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CLI::ValidationError("submit", "cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  if (s.str().size() > kMaxSceneFileBytes) {
    throw CLI::ValidationError("submit", path + " is larger than a scene may be");
  }
  return s.str();
}

void add_submit(CLI::App& app) {
  struct Args {
    std::string scene;
    std::string request_id;
    int priority = 0;
    std::vector<std::string> labels;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "submit", "queue a scene (or every scene of a sweep file) on edwardsd; prints the job ids");
  cmd->add_option("SCENE", a->scene, "scene or sweep JSON file")->required();
  cmd->add_option("--request-id", a->request_id, "idempotency key: a retry returns the same job");
  cmd->add_option("--priority", a->priority, "higher runs first");
  // One value per --label, so that `--label k=v SCENE.json` leaves SCENE to the positional.
  cmd->add_option("--label", a->labels, "KEY=VALUE (repeatable)")->allow_extra_args(false);
  cmd->callback([a] {
    const std::string text = read_scene_file(a->scene);
    // A sweep file becomes one job per scene; anything else goes to the server as it is
    // (which names what is wrong with it).
    std::vector<std::string> scenes;
    const nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
    if (is_sweep(parsed)) {
      try {
        for (const nlohmann::json& s : expand_sweep(parsed)) scenes.push_back(s.dump());
      } catch (const SceneError& e) {
        std::fprintf(stderr, "edwards: invalid sweep file %s: %s\n", a->scene.c_str(), e.what());
        throw CLI::RuntimeError(2);
      }
    } else {
      scenes.push_back(text);
    }
    const auto jobs = v1::Jobs::NewStub(server_channel());
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      v1::SubmitJobRequest request;
      request.set_scene_json(scenes[i]);
      if (!a->request_id.empty()) {
        request.set_request_id(scenes.size() == 1 ? a->request_id
                                                  : a->request_id + "-" + std::to_string(i + 1));
      }
      request.set_priority(a->priority);
      for (const std::string& l : a->labels) {
        const auto eq = l.find('=');
        (*request.mutable_labels())[l.substr(0, eq)] =
            eq == std::string::npos ? "" : l.substr(eq + 1);
      }
      grpc::ClientContext context;
      authorize(context);
      v1::Job job;
      const grpc::Status status = jobs->SubmitJob(&context, request, &job);
      if (!status.ok()) fail(context, status);
      std::printf("%s\n", job.id().c_str());
    }
  });
}

void add_status(CLI::App& app) {
  struct Args {
    std::string id;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("status", "one job: state, taps, mean phi");
  cmd->add_option("ID", a->id, "job id or jobs/ID")->required();
  cmd->add_flag("--json", a->json, "print the job as JSON");
  cmd->callback([a] {
    const auto jobs = v1::Jobs::NewStub(server_channel());
    const v1::Job job = get_job(*jobs, a->id);
    if (a->json) {
      std::printf("%s", to_json(job).c_str());
    } else {
      print_job(job);
    }
  });
}

void add_watch(CLI::App& app) {
  auto id = std::make_shared<std::string>();
  CLI::App* cmd =
      app.add_subcommand("watch", "follow a job to its end (exit 0 if it succeeded, 1 otherwise)");
  cmd->add_option("ID", *id, "job id or jobs/ID")->required();
  cmd->callback([id] {
    const auto jobs = v1::Jobs::NewStub(server_channel());
    grpc::ClientContext context;
    v1::WatchJobRequest request;
    request.set_name(job_name(*id));
    const auto reader = jobs->WatchJob(&context, request);
    const bool terminal = isatty(STDERR_FILENO) == 1;
    v1::JobProgress p;
    v1::JobProgress last;
    int printed_taps = -1;
    while (reader->Read(&p)) {
      last = p;
      const bool running = p.state() == v1::Job::RUNNING;
      // A terminal gets a bar rewritten in place; a log gets a line per tap.
      if (!terminal && p.taps_done() == printed_taps && running) continue;
      printed_taps = p.taps_done();
      constexpr int kWidth = 30;
      const int filled = p.taps_total() > 0 ? kWidth * p.taps_done() / p.taps_total() : 0;
      std::string line = p.name() + " " + v1::Job::State_Name(p.state()) + " ";
      if (terminal)
        line += "[" + std::string(filled, '#') + std::string(kWidth - filled, ' ') + "] ";
      char buffer[200];
      std::snprintf(buffer, sizeof(buffer), "tap %d/%d", p.taps_done(), p.taps_total());
      line += buffer;
      if (p.taps_done() > 0) {
        std::snprintf(buffer, sizeof(buffer), "  phi %.6f  mean %.6f +- %.6f", p.last_phi(),
                      p.summary().mean(),
                      0.5 * (p.summary().mean_ci95().hi() - p.summary().mean_ci95().lo()));
        line += buffer;
      }
      if (running) {
        std::snprintf(buffer, sizeof(buffer), "  %.0f steps/s", p.steps_per_second());
        line += buffer;
        if (p.estimated_seconds_left() > 0) {
          std::snprintf(buffer, sizeof(buffer), "  %.0f s left", p.estimated_seconds_left());
          line += buffer;
        }
      }
      std::fprintf(stderr, terminal ? "\r%s\033[K" : "%s\n", line.c_str());
    }
    if (terminal) std::fputc('\n', stderr);
    const grpc::Status status = reader->Finish();
    if (!status.ok()) fail(context, status);
    if (!last.error_message().empty()) {
      std::fprintf(stderr, "edwards: %s failed: %s\n", last.name().c_str(),
                   last.error_message().c_str());
    }
    if (last.state() != v1::Job::SUCCEEDED) throw CLI::RuntimeError(1);
  });
}

void add_list(CLI::App& app) {
  struct Args {
    std::string state;
    std::string label;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("list", "jobs on edwardsd, oldest first");
  cmd->add_option("--state", a->state, "QUEUED, RUNNING, SUCCEEDED, FAILED or CANCELLED");
  cmd->add_option("--label", a->label, "KEY or KEY=VALUE");
  cmd->add_flag("--json", a->json, "one JSON job per line");
  cmd->callback([a] {
    v1::ListJobsRequest request;
    if (!a->state.empty()) {
      v1::Job::State state;
      if (!v1::Job::State_Parse(a->state, &state)) {
        throw CLI::ValidationError("--state", "unknown state '" + a->state + "'");
      }
      request.set_state(state);
    }
    request.set_label(a->label);
    request.set_page_size(1000);
    const auto jobs = v1::Jobs::NewStub(server_channel());
    do {
      grpc::ClientContext context;
      v1::ListJobsResponse response;
      const grpc::Status status = jobs->ListJobs(&context, request, &response);
      if (!status.ok()) fail(context, status);
      for (const v1::Job& j : response.jobs()) {
        if (a->json) {
          std::printf("%s\n", to_json(j, false).c_str());
        } else {
          print_job(j);
        }
      }
      request.set_page_token(response.next_page_token());
    } while (!request.page_token().empty());
  });
}

void add_cancel(CLI::App& app) {
  auto id = std::make_shared<std::string>();
  CLI::App* cmd =
      app.add_subcommand("cancel", "stop a job at its next tap boundary (its taps are kept)");
  cmd->add_option("ID", *id, "job id or jobs/ID")->required();
  cmd->callback([id] {
    const auto jobs = v1::Jobs::NewStub(server_channel());
    grpc::ClientContext context;
    authorize(context);
    v1::CancelJobRequest request;
    request.set_name(job_name(*id));
    v1::Job job;
    const grpc::Status status = jobs->CancelJob(&context, request, &job);
    if (!status.ok()) fail(context, status);
    print_job(job);
  });
}

void add_extend(CLI::App& app) {
  struct Args {
    std::string id;
    std::int32_t taps = 0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "extend", "more taps for a finished job: it continues to N taps in all from its last tap");
  cmd->add_option("ID", a->id, "job id or jobs/ID")->required();
  cmd->add_option("--taps", a->taps, "the job's new total of taps (more than it has)")->required();
  cmd->callback([a] {
    const auto jobs = v1::Jobs::NewStub(server_channel());
    grpc::ClientContext context;
    authorize(context);
    v1::ExtendJobRequest request;
    request.set_name(job_name(a->id));
    request.set_taps(a->taps);
    v1::Job job;
    const grpc::Status status = jobs->ExtendJob(&context, request, &job);
    if (!status.ok()) fail(context, status);
    print_job(job);
  });
}

void add_taps(CLI::App& app) {
  struct Args {
    std::string id;
    bool csv = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("taps", "the stored taps of a job (JSON, or --csv)");
  cmd->add_option("ID", a->id, "job id or jobs/ID")->required();
  cmd->add_flag("--csv", a->csv, "the tap CSV of `edwards run --csv`");
  cmd->callback([a] {
    const auto results = v1::Results::NewStub(server_channel());
    grpc::ClientContext context;
    v1::ListTapsRequest request;
    request.set_parent(job_name(a->id));
    v1::ListTapsResponse response;
    const grpc::Status status = results->ListTaps(&context, request, &response);
    if (!status.ok()) fail(context, status);
    if (!a->csv) {
      std::printf("%s", to_json(response).c_str());
      return;
    }
    const bool with_stress = response.taps_size() > 0 && response.taps(0).has_stress();
    std::string out = TapCsvWriter::header(with_stress) + '\n';
    for (const v1::Tap& t : response.taps()) {
      out += TapCsvWriter::row(convert::to_record(t), with_stress);
    }
    std::fwrite(out.data(), 1, out.size(), stdout);
  });
}

}  // namespace

void add_job_commands(CLI::App& app) {
  add_submit(app);
  add_status(app);
  add_watch(app);
  add_list(app);
  add_cancel(app);
  add_extend(app);
  add_taps(app);
}

}  // namespace edwards::cli
