// A fixed set of threads running posted tasks in order: the server's disk and database pools, so
// that gRPC handlers never block on I/O.
#ifndef PRIMESH_SERVER_THREAD_POOL_H_
#define PRIMESH_SERVER_THREAD_POOL_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace primesh::server {

class ThreadPool {
 public:
  ThreadPool(std::string name, int threads);
  // Runs the tasks already posted, then joins.
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Queues `task`; it runs on one of the pool's threads.
  void Post(std::function<void()> task);

 private:
  void Loop();

  std::string name_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace primesh::server

#endif  // PRIMESH_SERVER_THREAD_POOL_H_
