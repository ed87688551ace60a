#include "hmcl/launch/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace hmcl::launch {
namespace {

volatile sig_atomic_t g_stop_requested = 0;
int g_wake_pipe[2] = {-1, -1};

void wake() {
  if (g_wake_pipe[1] >= 0) {
    const char byte = 1;
    [[maybe_unused]] const ssize_t n = ::write(g_wake_pipe[1], &byte, 1);
  }
}
void onChildSignal(int) {
  const int saved = errno;
  wake();
  errno = saved;
}
void onStopSignal(int) {
  const int saved = errno;
  g_stop_requested = 1;
  wake();
  errno = saved;
}

std::string describeExit(int status) {
  if (WIFSIGNALED(status))
    return std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" + ::strsignal(WTERMSIG(status)) +
           ")";
  const int code = WEXITSTATUS(status);
  return "exit code " + std::to_string(code) + (code == 127 ? " (program not found or not executable?)" : "");
}

}  // namespace

struct Supervisor::Child {
  ModuleSpec spec;
  pid_t pid = -1;
  int out_fd = -1, err_fd = -1;
  std::string out_buffer, err_buffer;
  double started_at = 0.0;
  double next_start = -1.0;  // time to (re)start; < 0: not scheduled
  int restarts = 0;
  int backoff_level = 0;
  bool done = false;      // ended for good
  bool stopping = false;  // the supervisor sent SIGTERM
};

Supervisor::Supervisor(LaunchPlan plan, FILE* out, FILE* err) : plan_(std::move(plan)), out_(out), err_(err) {
  if (g_wake_pipe[0] < 0 && ::pipe2(g_wake_pipe, O_CLOEXEC | O_NONBLOCK) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  struct sigaction sa {};
  sa.sa_handler = onChildSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART | SA_NOCLDSTOP;
  ::sigaction(SIGCHLD, &sa, nullptr);
  ::signal(SIGPIPE, SIG_IGN);  // a closed terminal must not kill the supervisor
  g_stop_requested = 0;
  for (const auto& spec : plan_.modules) {
    children_.push_back(std::make_unique<Child>());
    children_.back()->spec = spec;
  }
}

Supervisor::~Supervisor() {
  for (const auto& child : children_) {
    if (child->pid > 0) {
      ::kill(-child->pid, SIGKILL);
      ::waitpid(child->pid, nullptr, 0);
    }
    if (child->out_fd >= 0) ::close(child->out_fd);
    if (child->err_fd >= 0) ::close(child->err_fd);
  }
}

void Supervisor::requestStop() { onStopSignal(0); }

void Supervisor::installSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

int Supervisor::restarts(const std::string& module) const {
  for (const auto& child : children_)
    if (child->spec.name == module) return child->restarts;
  return 0;
}

double Supervisor::now() const {
  static const auto start = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int Supervisor::run() {
  const double t0 = now();
  for (const auto& child : children_) child->next_start = t0 + child->spec.start_delay_s;
  std::fprintf(err_, "hmcl-launch: %zu module(s) from %s\n", children_.size(), plan_.file.c_str());
  std::fflush(err_);
  while (!g_stop_requested) {
    const double t = now();
    for (const auto& child : children_) {
      if (child->pid < 0 && !child->done && child->next_start >= 0 && t >= child->next_start) start(*child);
    }
    reapAll();
    if (stop_all_at_ >= 0 && now() >= stop_all_at_) break;
    const bool all_done = std::all_of(children_.begin(), children_.end(), [](const auto& c) { return c->done; });
    if (all_done) break;
    double timeout = 1.0;
    for (const auto& child : children_)
      if (child->pid < 0 && !child->done && child->next_start >= 0)
        timeout = std::min(timeout, child->next_start - now());
    if (stop_all_at_ >= 0) timeout = std::min(timeout, stop_all_at_ - now());
    waitForEvents(std::max(0.0, timeout));
  }
  if (g_stop_requested) std::fprintf(err_, "hmcl-launch: stop requested\n");
  stopAll();
  std::fprintf(err_, "hmcl-launch: all modules stopped%s\n", failed_ ? " (at least one failed)" : "");
  std::fflush(err_);
  return failed_ ? 1 : 0;
}

void Supervisor::start(Child& child) {
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::vector<char*> argv;
  for (auto& arg : child.spec.argv) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  std::fflush(out_);
  std::fflush(err_);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Own process group: a terminal's Ctrl-C reaches the supervisor only, which stops modules in order.
    ::setpgid(0, 0);
    // Not in the terminal's foreground group: reading the terminal would stop it (SIGTTIN).
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::dup2(out_pipe[1], STDOUT_FILENO);
    ::dup2(err_pipe[1], STDERR_FILENO);
    for (int sig : {SIGINT, SIGTERM, SIGCHLD, SIGPIPE}) ::signal(sig, SIG_DFL);
    for (const auto& [name, value] : child.spec.env) ::setenv(name.c_str(), value.c_str(), 1);
    ::execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot execute %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: whichever runs first
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  child.out_fd = out_pipe[0];
  child.err_fd = err_pipe[0];
  ::fcntl(child.out_fd, F_SETFL, O_NONBLOCK);
  ::fcntl(child.err_fd, F_SETFL, O_NONBLOCK);
  child.pid = pid;
  child.started_at = now();
  child.next_start = -1.0;
  std::fprintf(err_, "hmcl-launch: started %s (pid %d): %s\n", child.spec.name.c_str(), static_cast<int>(pid),
               shellJoin(child.spec.argv).c_str());
  std::fflush(err_);
}

void Supervisor::pumpOutput(Child& child, int fd, bool eof) {
  std::string& buffer = fd == child.out_fd ? child.out_buffer : child.err_buffer;
  FILE* sink = fd == child.out_fd ? out_ : err_;
  char chunk[4096];
  while (true) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n > 0) {
      buffer.append(chunk, static_cast<size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EAGAIN (nothing more now) or EOF
  }
  size_t start = 0;
  for (size_t nl = buffer.find('\n'); nl != std::string::npos; nl = buffer.find('\n', start)) {
    std::fprintf(sink, "[%s] %.*s\n", child.spec.name.c_str(), static_cast<int>(nl - start), buffer.data() + start);
    start = nl + 1;
  }
  buffer.erase(0, start);
  if (eof && !buffer.empty()) {
    std::fprintf(sink, "[%s] %s\n", child.spec.name.c_str(), buffer.c_str());
    buffer.clear();
  }
  std::fflush(sink);
}

void Supervisor::waitForEvents(double timeout_s) {
  std::vector<pollfd> fds;
  std::vector<std::pair<Child*, int>> owners;
  fds.push_back({g_wake_pipe[0], POLLIN, 0});
  owners.push_back({nullptr, -1});
  for (const auto& child : children_) {
    for (int fd : {child->out_fd, child->err_fd}) {
      if (fd < 0) continue;
      fds.push_back({fd, POLLIN, 0});
      owners.push_back({child.get(), fd});
    }
  }
  const int n = ::poll(fds.data(), fds.size(), static_cast<int>(std::ceil(timeout_s * 1000.0)));
  if (n <= 0) return;
  if (fds[0].revents & POLLIN) {
    char drain[64];
    while (::read(g_wake_pipe[0], drain, sizeof drain) > 0) {
    }
  }
  for (size_t i = 1; i < fds.size(); ++i) {
    if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) pumpOutput(*owners[i].first, owners[i].second, false);
  }
}

void Supervisor::reapAll() {
  for (const auto& child : children_) {
    if (child->pid <= 0) continue;
    int status = 0;
    const pid_t r = ::waitpid(child->pid, &status, WNOHANG);
    if (r == child->pid) onExit(*child, status);
  }
}

void Supervisor::onExit(Child& child, int status) {
  // What the process wrote before it ended is still in the pipes.
  for (int* fd : {&child.out_fd, &child.err_fd}) {
    if (*fd < 0) continue;
    pumpOutput(child, *fd, true);
    ::close(*fd);
    *fd = -1;
  }
  const double run_s = now() - child.started_at;
  child.pid = -1;
  ExitRecord record{child.spec.name, WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                    WIFSIGNALED(status) ? WTERMSIG(status) : 0, run_s, child.stopping};
  exits_.push_back(record);
  const std::string how = describeExit(status);
  if (child.stopping) {
    child.done = true;
    std::fprintf(err_, "hmcl-launch: %s stopped (%s)\n", child.spec.name.c_str(), how.c_str());
    std::fflush(err_);
    return;
  }
  const bool crashed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // A signal is a crash; a non-zero exit code is the program reporting a failure.
  const char* verb = !crashed ? "ended" : WIFSIGNALED(status) ? "crashed" : "failed";
  const RestartPolicy policy = child.spec.restart;
  const bool restart = policy == RestartPolicy::kAlways || (policy == RestartPolicy::kOnFailure && crashed);
  const RestartSettings& settings = plan_.restart;
  if (restart && (settings.max_restarts < 0 || child.restarts < settings.max_restarts)) {
    if (run_s >= settings.reset_after_s) child.backoff_level = 0;
    const double delay =
        std::min(settings.max_backoff_s, settings.initial_backoff_s * std::pow(2.0, child.backoff_level));
    ++child.backoff_level;
    ++child.restarts;
    child.next_start = now() + delay;
    std::fprintf(err_, "hmcl-launch: %s %s (%s) after %.1f s; restart %d in %.1f s\n", child.spec.name.c_str(),
                 verb, how.c_str(), run_s, child.restarts, delay);
  } else {
    child.done = true;
    if (crashed) failed_ = true;
    std::fprintf(err_, "hmcl-launch: %s %s (%s) after %.1f s%s\n", child.spec.name.c_str(),
                 verb, how.c_str(), run_s,
                 restart ? ("; not restarted: " + std::to_string(child.restarts) + " restarts used").c_str() : "");
    if (child.spec.stops_all && stop_all_at_ < 0) {
      stop_all_at_ = now() + plan_.stop_all_delay_s;
      std::fprintf(err_, "hmcl-launch: %s ended, stopping the others in %.1f s\n", child.spec.name.c_str(),
                   plan_.stop_all_delay_s);
    }
  }
  std::fflush(err_);
}

void Supervisor::stopAll() {
  for (const auto& child : children_) {
    child->next_start = -1.0;
    child->stopping = true;  // whatever ends from now on ends for good
    if (child->pid < 0) child->done = true;
  }
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    Child& child = **it;
    if (child.pid < 0) continue;
    std::fprintf(err_, "hmcl-launch: stopping %s (pid %d)\n", child.spec.name.c_str(), static_cast<int>(child.pid));
    std::fflush(err_);
    ::kill(-child.pid, SIGTERM);
    const double deadline = now() + plan_.stop_timeout_s;
    while (child.pid > 0 && now() < deadline) {
      waitForEvents(std::min(0.1, std::max(0.0, deadline - now())));
      reapAll();
    }
    if (child.pid > 0) {
      std::fprintf(err_, "hmcl-launch: %s did not stop within %.1f s; killing it\n", child.spec.name.c_str(),
                   plan_.stop_timeout_s);
      ::kill(-child.pid, SIGKILL);
      int status = 0;
      ::waitpid(child.pid, &status, 0);
      onExit(child, status);
    }
  }
}

}  // namespace hmcl::launch
