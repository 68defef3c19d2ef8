#include "consensus/messages.h"

namespace cmap::consensus {
namespace {

// Header on the wire: sender (4), incarnation (4), round (4), phase (1), sweep (4).
constexpr std::size_t kHeaderBytes = 17;
constexpr std::size_t kKeyBytes = 8;
constexpr std::size_t kDoubleBytes = 8;
constexpr std::size_t kSequenceBytes = 4;  // a CDR sequence length

}  // namespace

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kRotation: return "rotation";
    case Phase::kPose: return "pose";
    case Phase::kRefine: return "refine";
    case Phase::kDone: return "done";
  }
  return "unknown";
}

MessageType TypeOf(const Message& m) { return static_cast<MessageType>(m.index()); }

const char* MessageTypeName(MessageType type) {
  switch (type) {
    case MessageType::kRotationEstimates: return "rotation_estimates";
    case MessageType::kPoseUpdates: return "pose_updates";
    case MessageType::kPoseEstimates: return "pose_estimates";
    case MessageType::kPeerStatus: return "peer_status";
    case MessageType::kCoarseContribution: return "coarse_contributions";
  }
  return "unknown";
}

const Header& HeaderOf(const Message& m) {
  return std::visit([](const auto& v) -> const Header& { return v.header; }, m);
}

std::size_t WireBytes(const Message& m) {
  struct Visitor {
    std::size_t operator()(const RotationEstimates& v) const {
      return kHeaderBytes + kSequenceBytes + v.values.size() * (kKeyBytes + 9 * kDoubleBytes);
    }
    std::size_t operator()(const PoseUpdates& v) const {
      return kHeaderBytes + kSequenceBytes + v.values.size() * (kKeyBytes + 6 * kDoubleBytes);
    }
    std::size_t operator()(const PoseEstimates& v) const {
      return kHeaderBytes + kSequenceBytes + v.values.size() * (kKeyBytes + 7 * kDoubleBytes);
    }
    std::size_t operator()(const PeerStatus& v) const {
      // change, cost (8 each), converged, warm and anchored (1 each), sizes
      // (4 + 4), neighbours (4 + 8 each).
      return kHeaderBytes + 2 * kDoubleBytes + 3 + 8 + kSequenceBytes + v.neighbours.size() * 8;
    }
    std::size_t operator()(const CoarseContribution& v) const {
      // Five sequences: pinned, block rows and cols (keys), 36 doubles a
      // block, gradient variables (keys), 6 doubles each.
      return kHeaderBytes + 5 * kSequenceBytes + v.pinned.size() * kKeyBytes +
             v.hessian.size() * (2 * kKeyBytes + 36 * kDoubleBytes) +
             v.gradient.size() * (kKeyBytes + 6 * kDoubleBytes);
    }
  };
  return std::visit(Visitor{}, m);
}

}  // namespace cmap::consensus
