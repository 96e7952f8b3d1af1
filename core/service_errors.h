#pragma once
// The service's stable error codes (`photohead serve`, docs/errors.md), values 50..59 of
// ErrorCode. They are ErrorCode values like those of error.h's enum, named here beside the
// service's vocabulary; errorCodeName() and exitCodeFor() know them.

#include "core/error.h"

namespace ph {

inline constexpr ErrorCode kErrorNotFound = ErrorCode(50);  // NOT_FOUND: no such head, job, file
// CONFLICT: the id or idempotency key is taken by another request, or the head's state
// does not allow the request
inline constexpr ErrorCode kErrorConflict = ErrorCode(51);
inline constexpr ErrorCode kErrorUploadTooLarge = ErrorCode(52);  // UPLOAD_TOO_LARGE: body limit
inline constexpr ErrorCode kErrorJobTimeout = ErrorCode(53);     // JOB_TIMEOUT: past the time limit
inline constexpr ErrorCode kErrorWorkerCrashed = ErrorCode(54);  // WORKER_CRASHED: worker died

}  // namespace ph
