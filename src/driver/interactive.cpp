// The interactive prompt (manual 10.6.2): a command may span lines, errors
// are reported and the session goes on, `end` or `quit` leaves.
#include <readline/history.h>
#include <readline/readline.h>

#include <cctype>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "driver/job.h"
#include "driver/utilities.h"

namespace flaps::driver {
namespace {

// `help` or `help NAME...` typed at the prompt prints reference pages (utilities.h).
bool helpLine(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  if (words.empty() || words[0] != "help") return false;
  for (size_t k = 1; k < words.size(); ++k)
    for (char c : words[k])
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '/' && c != '-') return false;
  add_history(line.c_str());
  printHelpPage(std::vector<std::string>(words.begin() + 1, words.end()), std::cout, std::cerr);
  return true;
}

}  // namespace

int interactiveSession() {
  Job job(true);
  std::string history;
  if (const char* h = std::getenv("HOME")) {
    history = std::string(h) + "/.apex_history";
    read_history(history.c_str());
  }
  std::string buffer;
  int lineNo = 0;       // lines typed so far, so messages can say which line
  int chunkStart = 1;
  int status = 0;
  std::cout << "apex: type commands; 'help' or 'help COMMAND' shows the reference pages; 'end' or 'quit' leaves\n";
  while (true) {
    char* raw = readline(buffer.empty() ? "apex> " : "...> ");
    if (!raw) {  // end of input (ctrl-D)
      std::cout << '\n';
      break;
    }
    std::string line(raw);
    std::free(raw);
    ++lineNo;
    if (buffer.empty() && helpLine(line)) continue;
    if (buffer.empty()) chunkStart = lineNo;
    buffer += line;
    buffer += '\n';
    lang::Deck deck;
    try {
      // Pad with blank lines so that line numbers count the whole session.
      deck = lang::parseDeck(std::string(static_cast<size_t>(chunkStart - 1), '\n') + buffer, "<stdin>");
    } catch (const lang::IncompleteInput&) {
      continue;  // an open brace, bracket, parenthesis or quote: read more
    } catch (const Error& e) {
      std::cerr << e.formatted() << std::endl;
      add_history(buffer.substr(0, buffer.size() - 1).c_str());
      buffer.clear();
      status = 1;
      continue;
    }
    if (buffer.find_first_not_of(" \t\n") != std::string::npos)
      add_history(buffer.substr(0, buffer.size() - 1).c_str());
    buffer.clear();
    int rc = job.run(deck);
    if (rc != 0) status = rc;
    if (deck.sawEnd) break;
    // exit(n) typed at the prompt ends the session with that status.
    if (job.exitRequested()) {
      status = rc;
      break;
    }
  }
  if (!history.empty()) write_history(history.c_str());
  return status;
}

}  // namespace flaps::driver
