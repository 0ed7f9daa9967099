#include "core/io/lossless_video.hpp"

#include <cstring>
#include <stdexcept>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/crc.h>
#include <libavutil/dict.h>
#include <libavutil/error.h>
}

namespace navcal::core {

std::uint32_t PixelChecksum(const cv::Mat& image) {
  const AVCRC* table = av_crc_get_table(AV_CRC_32_IEEE_LE);
  std::uint32_t crc = 0xFFFFFFFFu;
  const auto row_bytes = static_cast<std::size_t>(image.cols) * image.elemSize();
  for (int y = 0; y < image.rows; ++y) crc = av_crc(table, crc, image.ptr<std::uint8_t>(y), row_bytes);
  return crc ^ 0xFFFFFFFFu;
}

std::string VideoCodecName(VideoCodec codec) { return codec == VideoCodec::kFfv1 ? "ffv1" : "ffvhuff"; }

struct LosslessVideoWriter::State {
  std::string path;
  int width = 0, height = 0;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  std::int64_t next_pts = 0;
  bool header_written = false;
  bool closed = false;

  [[noreturn]] void Fail(const std::string& what, int code) const {
    char text[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(code, text, sizeof text);
    throw std::runtime_error(path + ": " + what + ": " + text);
  }
  void Check(int code, const std::string& what) const {
    if (code < 0) Fail(what, code);
  }
  // Sends `f` (nullptr: end of stream) and writes every packet the encoder returns.
  void Encode(const AVFrame* f) {
    Check(avcodec_send_frame(codec, f), "encoding a frame");
    while (true) {
      const int r = avcodec_receive_packet(codec, packet);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      Check(r, "encoding a frame");
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      Check(av_write_frame(format, packet), "writing a frame");  // unrefs the packet
    }
  }
  ~State() {
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format != nullptr) {
      if (format->pb != nullptr) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }
};

LosslessVideoWriter::LosslessVideoWriter(const std::string& path, int width_px, int height_px, double fps,
                                         VideoCodec codec)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.path = path;
  s.width = width_px;
  s.height = height_px;
  if (width_px <= 0 || height_px <= 0 || !(fps > 0.0)) throw std::runtime_error(path + ": bad video size or rate");
  s.Check(avformat_alloc_output_context2(&s.format, nullptr, "matroska", path.c_str()), "no Matroska muxer");
  s.format->flags |= AVFMT_FLAG_BITEXACT;  // no dates or library versions: the same frames, the same file
  const AVCodec* encoder = avcodec_find_encoder(codec == VideoCodec::kFfv1 ? AV_CODEC_ID_FFV1 : AV_CODEC_ID_FFVHUFF);
  if (encoder == nullptr) throw std::runtime_error(path + ": libavcodec has no " + VideoCodecName(codec) + " encoder");
  s.stream = avformat_new_stream(s.format, nullptr);
  s.codec = avcodec_alloc_context3(encoder);
  s.frame = av_frame_alloc();
  s.packet = av_packet_alloc();
  if (s.stream == nullptr || s.codec == nullptr || s.frame == nullptr || s.packet == nullptr)
    throw std::runtime_error(path + ": out of memory opening the video");
  s.codec->width = width_px;
  s.codec->height = height_px;
  s.codec->pix_fmt = AV_PIX_FMT_GRAY8;
  s.codec->time_base = av_d2q(1.0 / fps, 100000);
  s.codec->framerate = av_d2q(fps, 100000);
  s.codec->thread_count = 1;  // the caller gives the writer its own thread
  s.codec->flags |= AV_CODEC_FLAG_BITEXACT;
  if ((s.format->oformat->flags & AVFMT_GLOBALHEADER) != 0) s.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  s.Check(avcodec_open2(s.codec, encoder, nullptr), "cannot open the " + VideoCodecName(codec) + " encoder");
  s.Check(avcodec_parameters_from_context(s.stream->codecpar, s.codec), "codec parameters");
  s.stream->time_base = s.codec->time_base;
  s.stream->avg_frame_rate = s.codec->framerate;

  s.frame->format = AV_PIX_FMT_GRAY8;
  s.frame->width = width_px;
  s.frame->height = height_px;
  s.Check(av_frame_get_buffer(s.frame, 0), "frame buffer");

  s.Check(avio_open(&s.format->pb, path.c_str(), AVIO_FLAG_WRITE), "cannot create the file");
  AVDictionary* options = nullptr;
  av_dict_set(&options, "cluster_time_limit", "1000", 0);  // ms: what a kill can lose
  const int r = avformat_write_header(s.format, &options);
  av_dict_free(&options);
  s.Check(r, "writing the video header");
  s.header_written = true;
}

LosslessVideoWriter::~LosslessVideoWriter() {
  try {
    Close();
  } catch (const std::exception&) {
    // A destructor must not throw; Close() reports errors when called explicitly.
  }
}

void LosslessVideoWriter::Write(const cv::Mat& grey) {
  State& s = *state_;
  if (s.closed) throw std::logic_error("LosslessVideoWriter: frame after Close()");
  if (grey.type() != CV_8UC1 || grey.cols != s.width || grey.rows != s.height)
    throw std::runtime_error(s.path + ": frame is not " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                             " 8-bit grey");
  s.Check(av_frame_make_writable(s.frame), "frame buffer");
  for (int y = 0; y < s.height; ++y)
    std::memcpy(s.frame->data[0] + static_cast<std::ptrdiff_t>(y) * s.frame->linesize[0], grey.ptr(y),
                static_cast<std::size_t>(s.width));
  s.frame->pts = s.next_pts++;
  s.Encode(s.frame);
}

void LosslessVideoWriter::Flush() {
  if (state_->closed || state_->format->pb == nullptr) return;
  avio_flush(state_->format->pb);
}

void LosslessVideoWriter::Close() {
  State& s = *state_;
  if (s.closed) return;
  s.closed = true;
  s.Encode(nullptr);
  s.Check(av_write_trailer(s.format), "finishing the video");
  s.Check(avio_closep(&s.format->pb), "closing the video");
}

}  // namespace navcal::core
