#pragma once
// EXPECT_THROW_MESSAGE(statement, ExceptionType, substring): the statement throws ExceptionType (or a type
// derived from it) whose what() contains `substring`; otherwise a non-fatal failure that shows the message.

#include <gtest/gtest.h>

#include <string>

#define EXPECT_THROW_MESSAGE(statement, ExceptionType, substring)                                            \
    do                                                                                                       \
    {                                                                                                        \
        try                                                                                                  \
        {                                                                                                    \
            statement;                                                                                       \
            ADD_FAILURE() << "no " #ExceptionType " from " #statement;                                       \
        }                                                                                                    \
        catch (const ExceptionType& e_)                                                                      \
        {                                                                                                    \
            EXPECT_NE(std::string(e_.what()).find(substring), std::string::npos)                             \
                << #statement " threw '" << e_.what() << "', without '" << (substring) << "'";               \
        }                                                                                                    \
    } while (false)
