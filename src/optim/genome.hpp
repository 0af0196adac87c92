// Genome coding of the genetic algorithm (3.3.3, Eq. 3.32-3.38): float,
// integer and set genes mapped to [0, 1] and back.
#pragma once

#include <string>
#include <vector>

#include "optim/types.hpp"

namespace vitruvian::optim {

struct Gene {
  enum class Type { kFloat, kInteger, kSet };
  std::string name;
  Type type = Type::kFloat;
  double a = 0.0, b = 1.0;            ///< bounds of float and integer genes
  std::vector<std::string> elements;  ///< the set {e_1..e_m} of a set gene

  static Gene real(std::string name, double a, double b);
  static Gene integer(std::string name, long a, long b);
  static Gene set(std::string name, std::vector<std::string> elements);
};

class GenomeCoding {
 public:
  explicit GenomeCoding(std::vector<Gene> genes);
  int size() const { return static_cast<int>(genes_.size()); }
  const Gene& gene(int i) const { return genes_[static_cast<std::size_t>(i)]; }
  const std::vector<Gene>& genes() const { return genes_; }

  /// Value -> [0, 1]: Eq. 3.32 (float), 3.34 (integer), 3.37 (set; the value
  /// is the element's 0-based index).
  double encode(int gene, double value) const;
  /// [0, 1] -> value: Eq. 3.33, 3.35 (rounded), 3.38 (0-based set index).
  /// Coded values outside [0, 1] are clamped first.
  double decode(int gene, double coded) const;
  Eigen::RowVectorXd encode(ConstStateRef values) const;
  Eigen::RowVectorXd decode(ConstStateRef coded) const;
  StateMatrix decode_all(ConstStatesRef coded) const;
  /// The element a decoded set gene names.
  const std::string& element(int gene, double decoded) const;

 private:
  std::vector<Gene> genes_;
};

}  // namespace vitruvian::optim
