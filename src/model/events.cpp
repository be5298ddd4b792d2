#include "model/events.hpp"

namespace tra {

const char* EventName(EventKind kind) {
  switch (kind) {
    case EventKind::kStick: return "stick";
    case EventKind::kReverse: return "reverse";
    case EventKind::kBreakPlus: return "break+";
    case EventKind::kBreakMinus: return "break-";
    case EventKind::kStopPlus: return "stop+";
    case EventKind::kStopMinus: return "stop-";
  }
  return "?";
}

}  // namespace tra
