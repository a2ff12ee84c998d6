#include "eval/dataset/depth_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "eval/dataset/depth_png.h"
#include "metrics/base/file_io.h"
#include "metrics/base/progress.h"

namespace rio10 {
namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little,
              "the depth store is written in the machine's byte order: little-endian only");

namespace {

constexpr char kMagic[8] = {'R', 'I', 'O', '1', '0', 'D', 'P', 'T'};
constexpr std::uint32_t kVersion = 2;
constexpr std::size_t kHeaderBytes = 64;
constexpr std::size_t kEntryBytes = 48;

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t split;
  std::uint64_t frame_count;
  std::uint64_t index_offset;
  std::uint64_t index_bytes;
  std::uint64_t file_bytes;
  std::uint64_t index_checksum;
  std::uint32_t codec;
  std::uint32_t reserved;
};
static_assert(sizeof(Header) == kHeaderBytes);

struct Entry {
  std::uint64_t key;
  std::uint64_t offset;
  std::uint64_t stored_bytes;
  std::uint32_t width;
  std::uint32_t height;
  std::uint64_t checksum;
  std::uint32_t transform;
  std::uint32_t reserved;
};
static_assert(sizeof(Entry) == kEntryBytes);

std::uint64_t IndexChecksum(const void* data, std::size_t bytes) {
  return XXH3_64bits(data, bytes);
}

FrameId FrameOfKey(std::uint64_t key) {
  FrameId id;
  id.sequence.scene = static_cast<int>(key >> 40);
  id.sequence.scan = static_cast<int>((key >> 24) & 0xffff);
  id.index = static_cast<int>(key & 0xffffff);
  return id;
}

bool PreadAll(int fd, void* buffer, std::size_t bytes, std::uint64_t offset) {
  auto* p = static_cast<char*>(buffer);
  while (bytes > 0) {
    const ssize_t n = ::pread(fd, p, bytes, static_cast<off_t>(offset));
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<std::size_t>(n);
    offset += static_cast<std::uint64_t>(n);
  }
  return true;
}

// Streams frames to a temporary file next to `out`, then renames it into place.
class StoreWriter {
 public:
  static Expected<StoreWriter> Create(const fs::path& out, Split split, DepthCodec codec) {
    StoreWriter w;
    w.out_ = out;
    if (out.has_parent_path()) {
      std::error_code ec;
      fs::create_directories(out.parent_path(), ec);
    }
    Expected<TempFile> temp = CreateTempFile(out.parent_path(), out.filename().string());
    if (!temp) return Error{out.string() + ": cannot create the depth store: " + temp.message()};
    w.tmp_ = temp->path;
    w.file_ = ::fdopen(temp->fd, "wb");
    if (!w.file_) {
      ::close(temp->fd);
      fs::remove(w.tmp_);
      return Error{out.string() + ": cannot create the depth store"};
    }
    w.split_ = split;
    w.codec_ = codec;
    const Header blank{};
    if (std::fwrite(&blank, sizeof(blank), 1, w.file_) != 1) {
      return Error{out.string() + ": write failed"};
    }
    w.offset_ = kHeaderBytes;
    return w;
  }
  StoreWriter() = default;
  StoreWriter(StoreWriter&& other) noexcept { *this = std::move(other); }
  StoreWriter& operator=(StoreWriter&& other) noexcept {
    std::swap(out_, other.out_);
    std::swap(tmp_, other.tmp_);
    std::swap(file_, other.file_);
    std::swap(split_, other.split_);
    std::swap(codec_, other.codec_);
    std::swap(offset_, other.offset_);
    std::swap(entries_, other.entries_);
    return *this;
  }
  ~StoreWriter() {
    if (file_) {
      std::fclose(file_);
      std::error_code ec;
      fs::remove(tmp_, ec);
    }
  }

  Status Add(const FrameId& frame, int width, int height, const EncodedDepth& encoded) {
    const std::string& bytes = encoded.bytes;
    if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
      return Error{out_.string() + ": write failed (disk full?)"};
    }
    entries_.push_back(Entry{frame.Key(), offset_, bytes.size(), static_cast<std::uint32_t>(width),
                             static_cast<std::uint32_t>(height), encoded.checksum,
                             static_cast<std::uint32_t>(encoded.transform), 0});
    offset_ += bytes.size();
    return OkStatus();
  }

  Expected<std::uint64_t> Finish() {
    const std::uint64_t index_bytes = entries_.size() * kEntryBytes;
    if (!entries_.empty() &&
        std::fwrite(entries_.data(), kEntryBytes, entries_.size(), file_) != entries_.size()) {
      return Error{out_.string() + ": write failed (disk full?)"};
    }
    Header header{};
    std::memcpy(header.magic, kMagic, sizeof(kMagic));
    header.version = kVersion;
    header.split = static_cast<std::uint32_t>(split_);
    header.frame_count = entries_.size();
    header.index_offset = offset_;
    header.index_bytes = index_bytes;
    header.file_bytes = offset_ + index_bytes;
    header.index_checksum = IndexChecksum(entries_.data(), index_bytes);
    header.codec = static_cast<std::uint32_t>(codec_);
    if (std::fseek(file_, 0, SEEK_SET) != 0 ||
        std::fwrite(&header, sizeof(header), 1, file_) != 1 || std::fflush(file_) != 0 ||
        ::fsync(::fileno(file_)) != 0) {
      return Error{out_.string() + ": write failed"};
    }
    std::fclose(file_);
    file_ = nullptr;
    if (Status placed = RenameIntoPlace(tmp_, out_, /*durable=*/true); !placed.ok()) {
      return Error{out_.string() +
                   ": cannot rename the finished store into place: " + placed.message()};
    }
    return header.file_bytes;
  }

 private:
  fs::path out_, tmp_;
  std::FILE* file_ = nullptr;
  Split split_ = Split::kVal;
  DepthCodec codec_ = DepthCodec::kLz4;
  std::uint64_t offset_ = 0;
  std::vector<Entry> entries_;
};

}  // namespace

// Per reading thread: the stored bytes of the frame being decoded and the codec state.
struct ReadScratch {
  GrowOnlyBuffer stored;
  DepthCodecScratch codec;
};

struct DepthStore::Impl {
  fs::path path;
  int fd = -1;
  Split split = Split::kVal;
  DepthCodec codec = DepthCodec::kLz4;
  std::vector<Entry> entries;
  std::unordered_map<FrameId, std::size_t> index;
  mutable tbb::enumerable_thread_specific<ReadScratch> scratch;
  ~Impl() {
    if (fd >= 0) ::close(fd);
  }
};

DepthStore::DepthStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DepthStore::DepthStore(DepthStore&&) noexcept = default;
DepthStore& DepthStore::operator=(DepthStore&&) noexcept = default;
DepthStore::~DepthStore() = default;

Expected<DepthStore> DepthStore::Open(const fs::path& path) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  const std::string name = path.string();
  impl->fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (impl->fd < 0) return Error{name + ": cannot open the depth store"};
  struct stat st {};
  if (::fstat(impl->fd, &st) != 0) return Error{name + ": cannot stat the depth store"};
  const auto file_bytes = static_cast<std::uint64_t>(st.st_size);
  Header header{};
  if (file_bytes < kHeaderBytes || !PreadAll(impl->fd, &header, sizeof(header), 0)) {
    return Error{name + ": not a depth store (shorter than its 64-byte header)"};
  }
  if (std::memcmp(header.magic, kMagic, sizeof(kMagic)) != 0) {
    return Error{name + ": not a depth store (wrong magic; make one with `rio10 pack-depth`)"};
  }
  if (header.version != kVersion) {
    return Error{name + ": depth store format version " + std::to_string(header.version) +
                 ", this toolkit reads version " + std::to_string(kVersion) +
                 ": re-pack it with `rio10 pack-depth`"};
  }
  if (header.codec != static_cast<std::uint32_t>(DepthCodec::kLz4) &&
      header.codec != static_cast<std::uint32_t>(DepthCodec::kZstd)) {
    return Error{name + ": damaged depth store header (unknown codec " +
                 std::to_string(header.codec) + ")"};
  }
  if (header.file_bytes != file_bytes) {
    return Error{name + ": truncated or damaged depth store: " + std::to_string(file_bytes) +
                 " bytes, its header says " + std::to_string(header.file_bytes)};
  }
  // frame_count is bounded by the file size first, so frame_count * kEntryBytes cannot wrap.
  if (header.split > static_cast<std::uint32_t>(Split::kTest) ||
      header.frame_count > file_bytes / kEntryBytes ||
      header.index_bytes != header.frame_count * kEntryBytes ||
      header.index_offset + header.index_bytes != file_bytes ||
      header.index_offset < kHeaderBytes) {
    return Error{name + ": damaged depth store header"};
  }
  impl->split = static_cast<Split>(header.split);
  impl->codec = static_cast<DepthCodec>(header.codec);
  impl->entries.resize(header.frame_count);
  if (!PreadAll(impl->fd, impl->entries.data(), header.index_bytes, header.index_offset)) {
    return Error{name + ": cannot read the depth store index"};
  }
  if (IndexChecksum(impl->entries.data(), header.index_bytes) != header.index_checksum) {
    return Error{name + ": damaged depth store (index checksum mismatch)"};
  }
  for (std::size_t i = 0; i < impl->entries.size(); ++i) {
    const Entry& e = impl->entries[i];
    if (e.offset < kHeaderBytes || e.stored_bytes > header.index_offset ||
        e.offset > header.index_offset - e.stored_bytes) {
      return Error{name + ": damaged depth store (frame " + FrameOfKey(e.key).ToString() +
                   " points outside the data)"};
    }
    impl->index.emplace(FrameOfKey(e.key), i);
  }
  return DepthStore(std::move(impl));
}

const fs::path& DepthStore::path() const { return impl_->path; }
Split DepthStore::split() const { return impl_->split; }
DepthCodec DepthStore::codec() const { return impl_->codec; }
std::size_t DepthStore::size() const { return impl_->entries.size(); }
bool DepthStore::Contains(const FrameId& frame) const { return impl_->index.contains(frame); }

std::vector<FrameId> DepthStore::Frames() const {
  std::vector<FrameId> frames;
  frames.reserve(impl_->entries.size());
  for (const Entry& e : impl_->entries) frames.push_back(FrameOfKey(e.key));
  return frames;
}

std::optional<std::uint64_t> DepthStore::PixelChecksum(const FrameId& frame) const {
  const auto it = impl_->index.find(frame);
  if (it == impl_->index.end()) return std::nullopt;
  return impl_->entries[it->second].checksum;
}

Status DepthStore::Read(const FrameId& frame, DepthImage* depth_mm) const {
  const auto it = impl_->index.find(frame);
  // Messages are built only on failure: a read allocates nothing once the buffers are warm.
  const auto failure = [&](const std::string& what) {
    return Error{impl_->path.string() + ": frame " + frame.ToString() + ": " + what};
  };
  if (it == impl_->index.end()) {
    return Error{impl_->path.string() + ": frame " + frame.ToString() +
                 " is not in the depth store (packed for " + std::string(SplitName(impl_->split)) +
                 "; re-pack it for this split)"};
  }
  const Entry& e = impl_->entries[it->second];
  ReadScratch& scratch = impl_->scratch.local();
  std::uint8_t* stored = scratch.stored.Get(e.stored_bytes);
  if (!PreadAll(impl_->fd, stored, e.stored_bytes, e.offset)) {
    return failure("read error");
  }
  if (auto s = DecodeDepth(std::string_view(reinterpret_cast<const char*>(stored), e.stored_bytes),
                           impl_->codec, static_cast<DepthTransform>(e.transform),
                           static_cast<int>(e.width), static_cast<int>(e.height), &scratch.codec,
                           depth_mm);
      !s) {
    return failure("damaged depth store (" + s.message() + ")");
  }
  if (DepthPixelChecksum(depth_mm->pixels.data(), depth_mm->pixels.size()) != e.checksum) {
    return failure("checksum mismatch (damaged depth store)");
  }
  return OkStatus();
}

Expected<DepthImage> DepthStore::Read(const FrameId& frame) const {
  DepthImage depth;
  if (auto status = Read(frame, &depth); !status) return status.error();
  return depth;
}

Status WriteDepthStore(const fs::path& out, Split split, const std::vector<FrameId>& frames,
                       const std::vector<DepthImage>& depth_maps, const DepthCodecOptions& codec) {
  if (frames.size() != depth_maps.size()) {
    throw std::invalid_argument("WriteDepthStore: frames and depth maps differ in length");
  }
  auto writer = StoreWriter::Create(out, split, codec.codec);
  if (!writer) return writer.error();
  DepthCodecScratch scratch;
  EncodedDepth encoded;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (auto s = EncodeDepth(depth_maps[i], codec, &scratch, &encoded); !s) {
      return Error{out.string() + ": frame " + frames[i].ToString() + ": " + s.message()};
    }
    if (auto s = writer->Add(frames[i], depth_maps[i].width, depth_maps[i].height, encoded); !s) {
      return s.error();
    }
  }
  auto bytes = writer->Finish();
  if (!bytes) return bytes.error();
  return OkStatus();
}

Expected<PackDepthStats> PackDepthStore(const Dataset& dataset, const PackDepthOptions& options,
                                        const fs::path& out) {
  auto frames = dataset.ListFrames(options.split);
  if (!frames) return frames.error();
  if (auto why = CheckDepthCodecLevel(options.codec)) return Error{out.string() + ": " + *why};
  auto writer = StoreWriter::Create(out, options.split, options.codec.codec);
  if (!writer) return writer.error();
  PackDepthStats stats;
  Progress progress("pack-depth", frames->size(), options.quiet);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  tbb::enumerable_thread_specific<DepthCodecScratch> scratch;
  tbb::enumerable_thread_specific<DepthImage> depth_buffers;
  // Batches keep memory bounded and the file in frame order.
  constexpr std::size_t kBatch = 64;
  std::vector<EncodedDepth> encoded(kBatch);
  std::vector<std::pair<int, int>> sizes(kBatch);
  std::vector<std::optional<Error>> errors(kBatch);
  for (std::size_t start = 0; start < frames->size(); start += kBatch) {
    const std::size_t n = std::min(kBatch, frames->size() - start);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        errors[i].reset();
        const FrameId& frame = (*frames)[start + i];
        DepthImage& depth = depth_buffers.local();
        if (auto s = ReadDepthPngFast(dataset.DepthPath(frame), &depth); !s) {
          errors[i] = Error{"frame " + frame.ToString() + ": " + s.message()};
          return;
        }
        sizes[i] = {depth.width, depth.height};
        if (auto s = EncodeDepth(depth, options.codec, &scratch.local(), &encoded[i]); !s) {
          errors[i] = Error{"frame " + frame.ToString() + ": " + s.message()};
          return;
        }
        progress.Advance();
      });
    });
    for (std::size_t i = 0; i < n; ++i) {
      if (errors[i]) return *errors[i];
      if (auto s = writer->Add((*frames)[start + i], sizes[i].first, sizes[i].second, encoded[i]);
          !s) {
        return s.error();
      }
      stats.raw_bytes += static_cast<std::uint64_t>(sizes[i].first) * sizes[i].second * 2;
      ++stats.frames;
    }
  }
  auto bytes = writer->Finish();
  if (!bytes) return bytes.error();
  progress.Finish();
  stats.stored_bytes = *bytes;
  return stats;
}

}  // namespace rio10
