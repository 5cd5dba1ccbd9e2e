#ifndef ORPOSE_CORE_STATUS_MACROS_H_
#define ORPOSE_CORE_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

// Propagates a non-OK absl::Status out of the calling function.
#define ORPOSE_RETURN_IF_ERROR(expr)                 \
  do {                                               \
    const ::absl::Status orpose_status_ = (expr);    \
    if (!orpose_status_.ok()) return orpose_status_; \
  } while (false)

#define ORPOSE_CONCAT_INNER_(a, b) a##b
#define ORPOSE_CONCAT_(a, b) ORPOSE_CONCAT_INNER_(a, b)

// `ORPOSE_ASSIGN_OR_RETURN(auto x, F());` assigns the value of an OK StatusOr or returns
// its status.
#define ORPOSE_ASSIGN_OR_RETURN(lhs, expr) \
  ORPOSE_ASSIGN_OR_RETURN_IMPL_(ORPOSE_CONCAT_(orpose_statusor_, __LINE__), lhs, expr)
#define ORPOSE_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr) \
  auto statusor = (expr);                                  \
  if (!statusor.ok()) return statusor.status();            \
  lhs = std::move(statusor).value()

#endif  // ORPOSE_CORE_STATUS_MACROS_H_
