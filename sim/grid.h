/// @file
/// Regular grids over the world: the index arithmetic, and a tiled grid whose tiles are shared
/// copy-on-write, so that copying an EpisodeState (a snapshot) costs little and snapshots
/// share every tile that neither side has written since.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/geometry.h"

namespace mldm::sim {

struct GridSpec {
  Vec2 origin;  ///< lower-left corner of cell (0, 0)
  double resolution_m = 1.0;
  int nx = 0;
  int ny = 0;

  static GridSpec Covering(Vec2 lo, Vec2 hi, double resolution_m) {
    GridSpec g;
    g.origin = lo;
    g.resolution_m = resolution_m;
    g.nx = std::max(1, static_cast<int>(std::ceil((hi.x - lo.x) / resolution_m - 1e-9)));
    g.ny = std::max(1, static_cast<int>(std::ceil((hi.y - lo.y) / resolution_m - 1e-9)));
    return g;
  }
  std::size_t size() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
  int CellX(double x) const { return static_cast<int>(std::floor((x - origin.x) / resolution_m)); }
  int CellY(double y) const { return static_cast<int>(std::floor((y - origin.y) / resolution_m)); }
  bool Contains(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < nx && iy < ny; }
  std::size_t Index(int ix, int iy) const { return static_cast<std::size_t>(iy) * nx + ix; }
  Vec2 Center(int ix, int iy) const {
    return {origin.x + (ix + 0.5) * resolution_m, origin.y + (iy + 0.5) * resolution_m};
  }
  double CellArea() const { return resolution_m * resolution_m; }
};

/// A grid of T in square tiles of kTile x kTile cells, each tile shared until written.
template <typename T, int kTileLog2 = 5>
class TiledGrid {
 public:
  static constexpr int kTile = 1 << kTileLog2;

  TiledGrid() = default;
  TiledGrid(int nx, int ny, T fill) : nx_(nx), ny_(ny), fill_(fill) {
    tx_ = (nx + kTile - 1) / kTile;
    ty_ = (ny + kTile - 1) / kTile;
    tiles_.resize(static_cast<std::size_t>(tx_) * ty_);
  }

  int nx() const { return nx_; }
  int ny() const { return ny_; }

  T Get(int ix, int iy) const {
    const auto& tile = tiles_[TileIndex(ix, iy)];
    return tile ? (*tile)[CellInTile(ix, iy)] : fill_;
  }
  // Mutable access; clones the tile first if a snapshot still shares it.
  T& Mutable(int ix, int iy) {
    auto& tile = tiles_[TileIndex(ix, iy)];
    if (!tile) {
      tile = std::make_shared<Tile>();
      tile->fill(fill_);
    } else if (tile.use_count() > 1) {
      tile = std::make_shared<Tile>(*tile);
    }
    return (*tile)[CellInTile(ix, iy)];
  }
  // Copies the cells x0..x1 of row y into out (a tile's stretch at a time).
  void CopyRow(int x0, int x1, int y, T* out) const {
    for (int x = x0; x <= x1;) {
      const int end = std::min(x1, x | (kTile - 1));  // the last cell of this tile in the row
      const auto& tile = tiles_[TileIndex(x, y)];
      if (tile)
        std::copy_n(tile->data() + CellInTile(x, y), end - x + 1, out);
      else
        std::fill_n(out, end - x + 1, fill_);
      out += end - x + 1;
      x = end + 1;
    }
  }
  // False when the tile holding the cell has never been written: every cell in it is the fill.
  bool TileWritten(int ix, int iy) const { return tiles_[TileIndex(ix, iy)] != nullptr; }
  // Number of tiles that hold storage (a measure of memory, not of content).
  std::size_t AllocatedTiles() const {
    return static_cast<std::size_t>(std::count_if(tiles_.begin(), tiles_.end(), [](const auto& t) { return t != nullptr; }));
  }
  static constexpr std::size_t TileBytes() { return sizeof(Tile); }
  // The bytes a copy of this grid holds of its own: its tile pointers, and the tiles held by
  // exactly `holders` grids (called on a snapshot just taken, holders 2: the tiles it shares only
  // with the live grid it was copied from, so the ones no earlier snapshot holds).
  std::size_t OwnBytes(long holders) const {
    std::size_t own = 0;
    for (const auto& t : tiles_) own += (t && t.use_count() == holders) ? 1 : 0;
    return own * sizeof(Tile) + tiles_.capacity() * sizeof(std::shared_ptr<Tile>);
  }

  bool ContentEquals(const TiledGrid& o) const {
    if (nx_ != o.nx_ || ny_ != o.ny_) return false;
    for (int y = 0; y < ny_; ++y)
      for (int x = 0; x < nx_; ++x)
        if (!(Get(x, y) == o.Get(x, y))) return false;
    return true;
  }

 private:
  using Tile = std::array<T, kTile * kTile>;
  std::size_t TileIndex(int ix, int iy) const {
    return static_cast<std::size_t>(iy >> kTileLog2) * tx_ + (ix >> kTileLog2);
  }
  static std::size_t CellInTile(int ix, int iy) {
    return static_cast<std::size_t>(iy & (kTile - 1)) * kTile + (ix & (kTile - 1));
  }

  int nx_ = 0, ny_ = 0, tx_ = 0, ty_ = 0;
  T fill_{};
  std::vector<std::shared_ptr<Tile>> tiles_;
};

}  // namespace mldm::sim
