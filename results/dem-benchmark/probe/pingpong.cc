// Round trip of one cache line between two threads (two cores): the
// latency every cross-core hand-over of the DEM engine pays at least.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

int main()
{
  alignas(64) static std::atomic<int> flag{0};
  constexpr int n = 200000;
  std::thread other([] {
    for (int i = 0; i < n; ++i)
      {
        while (flag.load(std::memory_order_acquire) != 2 * i + 1)
          ;
        flag.store(2 * i + 2, std::memory_order_release);
      }
  });
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i)
    {
      flag.store(2 * i + 1, std::memory_order_release);
      while (flag.load(std::memory_order_acquire) != 2 * i + 2)
        ;
    }
  const double s =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  other.join();
  std::printf("cache-line round trip between two threads: %.0f ns\n", s / n * 1e9);
}
