#include "server_process.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "storage/run_file.h"

namespace edwards::test_support {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

ServerProcess::ServerProcess(const std::string& db, const std::string& log,
                             const std::vector<std::string>& args,
                             const std::vector<std::string>& env, bool wait_listening)
    : log_path_(log) {
  // Built before fork: the child of a threaded process should only exec.
  std::vector<std::string> environment = env;
  for (char** e = environ; *e != nullptr; ++e) environment.emplace_back(*e);
  std::vector<char*> envp;
  for (std::string& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv = {EDWARDS_BIN_DIR "/edwardsd", "--db", db, "--grpc",
                                   "127.0.0.1:0"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c;
  for (std::string& a : argv) c.push_back(a.data());
  c.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(fd, STDERR_FILENO);
    execve(c[0], c.data(), envp.data());
    _exit(127);
  }
  if (!wait_listening) return;
  // The log of one file may hold earlier servers' lines: count only lines written after ours
  // started.
  const std::size_t skip = read_file(log).size();
  const std::regex listening("gRPC listening on (127\\.0\\.0\\.1:[0-9]+)");
  const std::regex http_listening("HTTP listening on (127\\.0\\.0\\.1:[0-9]+)");
  const bool with_http = std::find(args.begin(), args.end(), "--http") != args.end();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string text = read_file(log);
    std::smatch m;
    const std::string mine = text.size() > skip ? text.substr(skip) : std::string();
    if (std::regex_search(mine, m, listening)) {
      address_ = m[1];
      if (!with_http) return;
      if (std::regex_search(mine, m, http_listening)) {
        http_address_ = m[1];
        return;
      }
    }
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("edwardsd exited at start: " + text);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill9();
  throw std::runtime_error("edwardsd did not start listening: " + read_file(log));
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) kill9();
}

std::shared_ptr<grpc::Channel> ServerProcess::channel() const {
  return grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
}

std::string ServerProcess::log() const { return read_file(log_path_); }

void ServerProcess::kill9() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
}

int ServerProcess::terminate() {
  if (pid_ <= 0) return -1;
  ::kill(pid_, SIGTERM);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int ServerProcess::wait_for_signal(double seconds) {
  if (pid_ <= 0) return -1;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1;
}

std::string small_scene(int taps, int checkpoint_every) {
  std::ifstream in(EDWARDS_SOURCE_DIR "/scenes/small/negative-g.json");
  nlohmann::json s = nlohmann::json::parse(in);
  s["name"] = "server-test";
  s["grains"] = {{{"count", 15}, {"sides", 10}, {"circumradius", 0.009}},
                 {{"count", 15}, {"sides", 10}, {"circumradius", 0.00636}}};
  s["box"]["width"] = 0.1;
  s["measure"]["test_volume"] = {{"x", 0.025}, {"y", 0.015}, {"size", 0.05}};
  s["protocol"]["taps"] = taps;
  s["protocol"]["period"] = 0.5;
  s["protocol"]["pulse_accel"] = 15;
  s["protocol"]["settle"] = "fixed";
  s["protocol"]["preparation_time"] = 1.0;
  s["checkpoint_every"] = checkpoint_every;
  return s.dump();
}

std::vector<double> reference_phi(const std::string& scene_json, const std::string& dir) {
  const std::string scene = dir + "/reference-scene.json";
  const std::string out = dir + "/reference.sqlite";
  std::ofstream(scene) << scene_json;
  std::filesystem::remove(out);
  const std::string command = std::string(EDWARDS_BIN_DIR "/edwards run ") + scene + " --out " +
                              out + " > " + dir + "/reference.log 2>&1";
  if (std::system(command.c_str()) != 0) {
    throw std::runtime_error("edwards run failed: " + read_file(dir + "/reference.log"));
  }
  std::vector<double> phi;
  for (const TapRecord& t : RunFile::open(out).taps()) phi.push_back(t.phi);
  return phi;
}

bool wait_for_taps(v1::Jobs::Stub& jobs, const std::string& name, int taps, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_name(name);
    v1::Job job;
    if (jobs.GetJob(&context, request, &job).ok() && job.taps_done() >= taps) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

WatchResult watch_to_end(v1::Jobs::Stub& jobs, const std::string& name) {
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::WatchJobRequest request;
  request.set_name(name);
  WatchResult result;
  const auto reader = jobs.WatchJob(&context, request);
  v1::JobProgress p;
  while (reader->Read(&p)) result.messages.push_back(p);
  result.status = reader->Finish();
  return result;
}

std::vector<double> stored_phi(const std::shared_ptr<grpc::Channel>& channel,
                               const std::string& name) {
  const auto results = v1::Results::NewStub(channel);
  grpc::ClientContext context;
  v1::ListTapsRequest request;
  request.set_parent(name);
  v1::ListTapsResponse response;
  const grpc::Status status = results->ListTaps(&context, request, &response);
  if (!status.ok()) throw std::runtime_error("ListTaps: " + status.error_message());
  std::vector<double> phi;
  for (const v1::Tap& t : response.taps()) phi.push_back(t.phi());
  return phi;
}

}  // namespace edwards::test_support
