// The paper's Fig. 6: map-update time per depth scan. A simulated D435 flies along a fixed path through
// a `forest` world (one scan per 1/6 s of flight); every scan is inserted into OcTrees at 0.1 m and 0.2 m
// (insertPointCloud), then, for the same tree and the same 4 m region, we time
//   - InstanceMap::update (the R-tree rebuild; BoxMode::Merged, and BoxMode::Voxels for reference),
//   - dynamicEDT3D rebuilt over the region (DynamicEDTOctomap construction + update()), the like-for-like
//     baseline for a map that follows the vehicle,
//   - dynamicEDT3D kept incrementally over a fixed box around the whole path (update() of the changes),
// and the nearest-distance query time of InstanceMap::distance against DynamicEDTOctomap::getDistance at
// the same random points. Writes one CSV row per scan and prints medians and ratios. Update and batch
// times are thread CPU time; single-query latencies are wall-clock (steady_clock).
//
//   bench_mapping [--scans 200] [--seed 0] [--queries 1000] [--out mapping.csv]   (--help)
#include <ompl_mav/environment/DepthCamera.h>
#include <ompl_mav/environment/InstanceMap.h>
#include <ompl_mav/environment/OctoMapMapper.h>
#include <ompl_mav/environment/WorldGenerators.h>
#include <ompl_mav/util/Arguments.h>

#include <dynamicEDT3D/dynamicEDTOctomap.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/CommandLine.h"
#include "common/Percentile.h"

namespace
{
namespace cli = ompl_mav::cli;
using cli::percentile;
using Clock = std::chrono::steady_clock;

/** This thread's CPU time (ms): update and batch timings use it, so that time slices lost to the other
 *  jobs of a shared machine do not count. Per-query latencies use the wall clock (steady_clock). */
double cpuMs()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

double msSince(double t0)
{
    return cpuMs() - t0;
}

octomap::point3d toOcto(const Eigen::Vector3d& p)
{
    return octomap::point3d(float(p.x()), float(p.y()), float(p.z()));
}

/** One map resolution: the mapper timed for insertPointCloud, its InstanceMap, and a second tree with
 *  change detection fed the same scans for the incremental EDT (so change detection does not slow the
 *  timed insertion). */
struct Channel
{
    Channel(double resolution, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, float maxDist)
        : mapper(settings(resolution)), incrementalMapper(settings(resolution))
    {
        incrementalEdt = std::make_unique<DynamicEDTOctomap>(maxDist, &incrementalMapper.tree(), toOcto(lo),
                                                             toOcto(hi), false);
    }
    static ompl_mav::OctoMapMapperSettings settings(double resolution)
    {
        ompl_mav::OctoMapMapperSettings s;
        s.resolution = resolution;
        return s;
    }

    ompl_mav::OctoMapMapper mapper;
    ompl_mav::OctoMapMapper incrementalMapper;
    ompl_mav::InstanceMap instanceMap{ompl_mav::InstanceMap::BoxMode::Merged}; // the timed map
    ompl_mav::InstanceMap voxelMap{ompl_mav::InstanceMap::BoxMode::Voxels};    // one box per voxel
    std::unique_ptr<DynamicEDTOctomap> incrementalEdt;
    std::vector<double> insertMs, rebuildMs, edtLocalMs, edtIncrementalMs, queryImUs, queryEdtUs, boxes,
        voxels;
    std::vector<double> batchImUs, batchSnapshotUs, batchEdtUs; // per scan: mean over a timed batch
    std::vector<double> rebuildVoxelMs, batchVoxelUs;           // the same for BoxMode::Voxels
    std::vector<double> distanceGap; // |EDT - InstanceMap| where both are below the EDT's clamp
};
struct Options
{
    unsigned scans = 200;
    std::uint64_t seed = 0;
    unsigned queries = 1000;
    std::string out = "mapping.csv";
};

/** Reads the command line into `o`; an exit status when the program must stop (--help, a bad value). */
std::optional<int> parse(int argc, char** argv, Options& o)
{
    cli::CommandLine commandLine("bench_mapping", "usage: bench_mapping [options]\n"
                                                  "Map-update and query time per depth scan along a forest "
                                                  "flight; writes a CSV and prints medians and ratios.\n");
    cli::OptionGroup& g = commandLine.group("Options");
    g.integer("scans", o.scans, 1, 100000, "depth scans along the flight (default 200)");
    cli::addSeed(g, o.seed, "forest world seed (default 0)");
    g.integer("queries", o.queries, 1, 1000000, "distance queries per scan and map (default 1000)");
    cli::addOut(g, o.out, "CSV, one row per scan (default mapping.csv)");
    return commandLine.parseOrExit(argc, argv);
}

/** The flight: x from -18 to 18 m at 1 m height (1.2 m/s at 6 Hz for 200 scans), weaving gently in y and
 *  yaw; a pose inside or next to a pillar is moved sideways until 0.5 m clear. */
std::vector<Eigen::Isometry3d> flightPoses(const ompl_mav::World& world, unsigned scans)
{
    std::vector<Eigen::Isometry3d> poses;
    for (unsigned i = 0; i < scans; ++i)
    {
        const double s = scans > 1 ? double(i) / double(scans - 1) : 0.0;
        Eigen::Vector3d p(-18.0 + 36.0 * s, 1.5 * std::sin(2.0 * ompl_mav::kPi * 2.0 * s), 1.0);
        for (int k = 1; world.distanceToObstacles(p) < 0.5 && k < 40; ++k)
            p.y() += (k % 2 == 1 ? 1.0 : -1.0) * 0.1 * k;
        const double yaw = 0.5 * std::sin(2.0 * ompl_mav::kPi * 5.0 * s);
        poses.push_back(ompl_mav::DepthCamera::pose(p, yaw));
    }
    return poses;
}

/** The box around the whole flight, `range` + 0.5 m wider, within the world's heights. */
void flightRegion(const std::vector<Eigen::Isometry3d>& poses, const ompl_mav::World& world, double range,
                  Eigen::Vector3d& lo, Eigen::Vector3d& hi)
{
    lo = Eigen::Vector3d::Constant(1e9);
    hi = -lo;
    for (const auto& T : poses)
    {
        lo = lo.cwiseMin(T.translation());
        hi = hi.cwiseMax(T.translation());
    }
    lo -= Eigen::Vector3d::Constant(range + 0.5);
    hi += Eigen::Vector3d::Constant(range + 0.5);
    lo.z() = std::max(lo.z(), world.lower.z());
    hi.z() = std::min(hi.z(), world.upper.z());
}

void writeHeader(std::ostream& csv)
{
    csv << "scan,x,y,z,points,raycast_ms";
    for (const char* r : {"01", "02"})
        for (const char* c :
             {"insert_ms", "boxes", "voxels", "instancemap_ms", "edt_local_ms", "edt_incremental_ms",
              "query_instancemap_us", "query_edt_us", "batch_instancemap_us", "batch_snapshot_us",
              "batch_edt_us", "instancemap_voxels_ms", "batch_voxels_us"})
            csv << "," << c << "_" << r;
    csv << "\n";
}

/** The scan's queries timed as one batch (no clock call per query): InstanceMap::distance, the same against
 *  one snapshot (no atomic load per query), the EDT, and the BoxMode::Voxels map. Returns their sum. */
double measureBatches(Channel& ch, const DynamicEDTOctomap& local, const std::vector<Eigen::Vector3d>& points)
{
    double acc = 0.0;
    double t0 = cpuMs();
    for (const auto& q : points)
        acc += ch.instanceMap.distance(q);
    ch.batchImUs.push_back(1e3 * msSince(t0) / double(points.size()));
    const auto snap = ch.instanceMap.snapshot();
    t0 = cpuMs();
    for (const auto& q : points)
        acc += ompl_mav::InstanceMap::distance(snap.get(), q);
    ch.batchSnapshotUs.push_back(1e3 * msSince(t0) / double(points.size()));
    t0 = cpuMs();
    for (const auto& q : points)
        acc += double(local.getDistance(toOcto(q)));
    ch.batchEdtUs.push_back(1e3 * msSince(t0) / double(points.size()));
    const auto voxelSnap = ch.voxelMap.snapshot();
    t0 = cpuMs();
    for (const auto& q : points)
        acc += ompl_mav::InstanceMap::distance(voxelSnap.get(), q);
    ch.batchVoxelUs.push_back(1e3 * msSince(t0) / double(points.size()));
    return acc;
}

/** One scan into one channel: every timing of the scan, and its CSV columns. Returns the checksum term. */
double measureScan(Channel& ch, const ompl_mav::DepthScan& scan, const Eigen::Vector3d& centre, double range,
                   float edtMaxDist, const std::vector<Eigen::Vector3d>& points, std::ostream& csv)
{
    double sink = 0.0;
    std::vector<double> scanQueryIm, scanQueryEdt;
    octomap::OcTree& tree = ch.mapper.tree();
    double t0 = cpuMs();
    ch.mapper.insert(scan);
    ch.insertMs.push_back(msSince(t0));

    t0 = cpuMs();
    ch.boxes.push_back(double(ch.instanceMap.update(tree, centre, range)));
    ch.rebuildMs.push_back(msSince(t0));
    ch.voxels.push_back(double(ch.instanceMap.voxelCount()));
    t0 = cpuMs();
    ch.voxelMap.update(tree, centre, range);
    ch.rebuildVoxelMs.push_back(msSince(t0));

    // dynamicEDT3D over the same region, built from the same tree.
    t0 = cpuMs();
    DynamicEDTOctomap local(edtMaxDist, &tree, toOcto(centre - Eigen::Vector3d::Constant(range)),
                            toOcto(centre + Eigen::Vector3d::Constant(range)), false);
    local.update();
    ch.edtLocalMs.push_back(msSince(t0));
    tree.enableChangeDetection(false); // the EDT switched it on; the timed tree must not pay for it
    tree.resetChangeDetection();

    ch.incrementalMapper.insert(scan);
    t0 = cpuMs();
    ch.incrementalEdt->update();
    ch.edtIncrementalMs.push_back(msSince(t0));

    for (const auto& q : points)
    {
        auto q0 = Clock::now();
        const double d = ch.instanceMap.distance(q);
        scanQueryIm.push_back(std::chrono::duration<double, std::micro>(Clock::now() - q0).count());
        const octomap::point3d oq = toOcto(q);
        q0 = Clock::now();
        const float e = local.getDistance(oq);
        scanQueryEdt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - q0).count());
        sink += d + double(e);
        if (e >= 0.0f && double(e) < 0.9 * range && std::isfinite(d))
            ch.distanceGap.push_back(std::abs(double(e) - d));
    }
    sink += measureBatches(ch, local, points);
    ch.queryImUs.insert(ch.queryImUs.end(), scanQueryIm.begin(), scanQueryIm.end());
    ch.queryEdtUs.insert(ch.queryEdtUs.end(), scanQueryEdt.begin(), scanQueryEdt.end());
    csv << "," << ch.insertMs.back() << "," << ch.boxes.back() << "," << ch.voxels.back() << ","
        << ch.rebuildMs.back() << "," << ch.edtLocalMs.back() << "," << ch.edtIncrementalMs.back() << ","
        << percentile(scanQueryIm, 0.5) << "," << percentile(scanQueryEdt, 0.5) << "," << ch.batchImUs.back()
        << "," << ch.batchSnapshotUs.back() << "," << ch.batchEdtUs.back() << "," << ch.rebuildVoxelMs.back()
        << "," << ch.batchVoxelUs.back();
    return sink;
}

/** The summary of one channel (map resolution `name`). */
void printChannel(const char* name, const Channel& ch)
{
    std::vector<double> ratioLocal, ratioIncremental;
    std::size_t metIncremental = 0;
    for (std::size_t i = 0; i < ch.rebuildMs.size(); ++i)
    {
        ratioLocal.push_back(ch.rebuildMs[i] / ch.edtLocalMs[i]);
        ratioIncremental.push_back(ch.rebuildMs[i] / ch.edtIncrementalMs[i]);
        metIncremental += ratioIncremental.back() <= 0.25 ? 1 : 0;
    }
    std::printf("\n[%s] voxels in range: median %.0f, max %.0f; merged into boxes: median %.0f, max %.0f\n",
                name, percentile(ch.voxels, 0.5), percentile(ch.voxels, 1.0), percentile(ch.boxes, 0.5),
                percentile(ch.boxes, 1.0));
    std::printf("  insertPointCloud      ms: median %8.3f  p95 %8.3f\n", percentile(ch.insertMs, 0.5),
                percentile(ch.insertMs, 0.95));
    std::printf("  InstanceMap rebuild   ms: median %8.3f  p95 %8.3f\n", percentile(ch.rebuildMs, 0.5),
                percentile(ch.rebuildMs, 0.95));
    std::printf("  rebuild, BoxMode::Voxels ms: median %8.3f  p95 %8.3f  (one box per voxel; batch query "
                "%.3f us)\n",
                percentile(ch.rebuildVoxelMs, 0.5), percentile(ch.rebuildVoxelMs, 0.95),
                percentile(ch.batchVoxelUs, 0.5));
    std::printf("  dynamicEDT3D region   ms: median %8.3f  p95 %8.3f\n", percentile(ch.edtLocalMs, 0.5),
                percentile(ch.edtLocalMs, 0.95));
    std::printf("  dynamicEDT3D incr.    ms: median %8.3f  p95 %8.3f\n", percentile(ch.edtIncrementalMs, 0.5),
                percentile(ch.edtIncrementalMs, 0.95));
    std::printf("  rebuild / EDT region  per scan: median %.4f   (target <= 0.25)\n",
                percentile(ratioLocal, 0.5));
    std::printf(
        "  rebuild / EDT incr.   per scan: median %.4f   (target <= 0.25; <= 0.25 on %zu of %zu scans)\n",
        percentile(ratioIncremental, 0.5), metIncremental, ratioIncremental.size());
    std::printf("  median rebuild / median EDT incr.: %.4f\n",
                percentile(ch.rebuildMs, 0.5) / percentile(ch.edtIncrementalMs, 0.5));
    std::printf("  query InstanceMap     us: median %.3f  p95 %.3f   (target median <= 1 us)\n",
                percentile(ch.queryImUs, 0.5), percentile(ch.queryImUs, 0.95));
    std::printf("  query EDT getDistance us: median %.3f  p95 %.3f\n", percentile(ch.queryEdtUs, 0.5),
                percentile(ch.queryEdtUs, 0.95));
    std::printf("  batch mean per query  us: InstanceMap %.3f, on one snapshot %.3f, EDT %.3f (medians "
                "over scans)\n",
                percentile(ch.batchImUs, 0.5), percentile(ch.batchSnapshotUs, 0.5),
                percentile(ch.batchEdtUs, 0.5));
    std::printf("  |EDT - exact| below the clamp: median %.3f m, p95 %.3f m (EDT measures cell centres)\n",
                percentile(ch.distanceGap, 0.5), percentile(ch.distanceGap, 0.95));
}

/** What one pair of clock reads costs here (us, median): it is included in every per-query time. */
double clockOverheadUs()
{
    std::vector<double> clockUs;
    for (int i = 0; i < 10000; ++i)
    {
        const auto c0 = Clock::now();
        clockUs.push_back(std::chrono::duration<double, std::micro>(Clock::now() - c0).count());
    }
    return percentile(clockUs, 0.5);
}
} // namespace

int main(int argc, char** argv)
{
    Options o;
    if (const auto exit = parse(argc, argv, o))
        return *exit;
    std::ofstream csv(o.out);
    if (!csv)
    {
        std::cerr << "bench_mapping: cannot write '" << o.out << "'\n";
        return 1;
    }
    const double range = 4.0;
    const float edtMaxDist = float(range);
    const ompl_mav::World world = ompl_mav::makeForest(o.seed, 0.2);
    ompl_mav::DepthCamera camera(ompl_mav::DepthCameraSettings{}, 1);
    const std::vector<Eigen::Isometry3d> poses = flightPoses(world, o.scans);
    Eigen::Vector3d lo, hi;
    flightRegion(poses, world, range, lo, hi);

    std::vector<std::unique_ptr<Channel>> channels;
    channels.push_back(std::make_unique<Channel>(0.1, lo, hi, edtMaxDist));
    channels.push_back(std::make_unique<Channel>(0.2, lo, hi, edtMaxDist));
    writeHeader(csv);

    std::mt19937_64 rng(o.seed + 17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Eigen::Vector3d> points(o.queries);
    std::vector<double> raycastMs;
    ompl_mav::DepthScan scan;
    double sink = 0.0;
    for (unsigned i = 0; i < o.scans; ++i)
    {
        const Eigen::Isometry3d& pose = poses[i];
        const Eigen::Vector3d centre = pose.translation();
        const double t0 = cpuMs();
        camera.scan(world, pose, scan);
        raycastMs.push_back(msSince(t0));
        // Query points: uniform in the region's cube, clipped to the world's height.
        for (auto& q : points)
        {
            q = centre + 0.75 * range * Eigen::Vector3d(u(rng), u(rng), u(rng));
            q.z() = std::clamp(q.z(), world.lower.z() + 0.05, world.upper.z() - 0.05);
        }
        csv << i << "," << centre.x() << "," << centre.y() << "," << centre.z() << "," << scan.points.size()
            << "," << raycastMs.back();
        for (auto& ch : channels)
            sink += measureScan(*ch, scan, centre, range, edtMaxDist, points, csv);
        csv << "\n";
        if ((i + 1) % 25 == 0)
            std::cerr << "scan " << (i + 1) << "/" << o.scans << "\n";
    }
    csv.close();
    if (!csv)
    {
        std::cerr << "bench_mapping: cannot write '" << o.out << "'\n";
        return 1;
    }

    std::printf("clock overhead per timed call: median %.3f us (included in the per-query times)\n",
                clockOverheadUs());
    std::printf(
        "bench_mapping: forest seed %llu, %u scans, %zu rays/scan, range %.1f m, EDT max distance %.1f m\n",
        static_cast<unsigned long long>(o.seed), o.scans, camera.rayDirections().size(), range,
        double(edtMaxDist));
    std::printf("raycast (true shapes) per scan: median %.2f ms\n", percentile(raycastMs, 0.5));
    const char* names[] = {"0.1 m", "0.2 m"};
    for (std::size_t c = 0; c < channels.size(); ++c)
        printChannel(names[c], *channels[c]);
    std::printf("\nCSV: %s (checksum %.3f)\n", o.out.c_str(), sink);
    return 0;
}
