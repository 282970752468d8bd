// A parallel loop over work items on plain std::threads. Items are handed out through an
// atomic counter, so the split depends on timing, but every item's result depends only on
// the item itself: images are the same whatever the thread count.
#pragma once
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace rt {

inline int resolve_threads(int requested) {
    if (requested > 0) return requested;
    unsigned hw = std::thread::hardware_concurrency();
    return hw ? (int)hw : 1;
}

// Calls fn(item, worker) for item in [0, count), worker in [0, threads).
template <class Fn>
void parallel_for(size_t count, int threads, Fn&& fn) {
    threads = std::max(1, std::min<int>(resolve_threads(threads), (int)std::max<size_t>(count, 1)));
    std::atomic<size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto work = [&](int worker) {
        try {
            for (size_t i; (i = next.fetch_add(1)) < count;) fn(i, worker);
        } catch (...) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            next = count;
        }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
    work(0);
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace rt
