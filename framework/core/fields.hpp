// A record's fields, listed once beside the record, so that everything that reads or
// writes them — schemas, property names, CSV columns, the store's text, the MPI
// archive — goes through one list and cannot disagree on a name or an order.
//
// A record of fields of one type lists them as `static constexpr auto fields()`, an
// array of Field; visit_fields(record, f) calls f(field, value) for each, in order.
#pragma once

#include <string_view>
#include <type_traits>

namespace poltrack {

template <class Record, class T>
struct Field {
  std::string_view name;     // as configurations and outputs spell it
  std::string_view unit;     // "" when it has none
  std::string_view meaning;  // what it is, as a definition says it
  T Record::*member;
  std::string_view doc = {};  // as an option: what it does, as `poltrack list` says it
};

template <class R, class F>
void visit_fields(R& record, F&& f) {
  for (const auto& field : std::remove_const_t<R>::fields()) f(field, record.*field.member);
}

}  // namespace poltrack
