// The report's stylesheet and script, embedded at build time from core/report/assets/.
#pragma once

namespace densereward::report_assets {
extern const char* const kCss;
extern const char* const kJs;
}  // namespace densereward::report_assets
