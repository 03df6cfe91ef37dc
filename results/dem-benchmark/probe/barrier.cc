// Cost of an OpenMP barrier on two threads with nothing to wait for: the
// engine's force pass has two a step.
#include <omp.h>

#include <cstdio>

int main()
{
  constexpr int n = 100000;
  for (int round = 0; round < 3; ++round)
    {
      double seconds = 0.;
#pragma omp parallel num_threads(2) reduction(max : seconds)
      {
        const double t0 = omp_get_wtime();
        for (int i = 0; i < n; ++i)
          {
#pragma omp barrier
          }
        seconds = omp_get_wtime() - t0;
      }
      std::printf("omp barrier, 2 threads: %.2f us\n", seconds / n * 1e6);
    }
}
